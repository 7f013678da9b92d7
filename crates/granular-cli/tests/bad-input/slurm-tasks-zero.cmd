# command: granular slurm good.toml --tasks 0 --out out
# error: --tasks 0: need at least 1
