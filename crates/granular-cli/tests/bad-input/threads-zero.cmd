# command: granular run good.toml --threads 0 --out out
# error: --threads 0: need at least 1
