# command: granular run good.toml --out run
# error: run is already a run directory (use --resume to continue it, or choose another --out)
