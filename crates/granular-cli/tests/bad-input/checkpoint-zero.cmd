# command: granular run good.toml --checkpoint-seconds 0 --out out
# error: --checkpoint-seconds 0: must be positive
