# command: granular slurm good.toml --tasks 3 --partition a;b --out out
# error: --partition a;b: expected a partition name from [A-Za-z0-9._-] (or a comma list)
