# command: granular slurm good.toml --tasks 3 --binary no/such/granular --out out
# error: --binary no/such/granular: no such file
