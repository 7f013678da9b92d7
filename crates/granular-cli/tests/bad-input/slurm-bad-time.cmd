# command: granular slurm good.toml --tasks 3 --time 4h --out out
# error: --time 4h: expected HH:MM:SS or D-HH:MM:SS, e.g. 04:00:00
