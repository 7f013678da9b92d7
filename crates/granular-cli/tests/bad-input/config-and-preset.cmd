# command: granular run good.toml --preset quick --out out
# error: give a CONFIG file or --preset, not both
