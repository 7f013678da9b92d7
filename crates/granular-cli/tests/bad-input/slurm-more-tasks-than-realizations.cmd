# command: granular slurm good.toml --tasks 4 --out out
# error: --tasks 4: more tasks than realizations (3): use at most 3
