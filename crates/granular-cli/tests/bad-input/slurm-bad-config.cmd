# command: granular slurm wrong-version.toml --tasks 1 --out out
# error: wrong-version.toml: version = 2 is not supported: this program reads version 1
