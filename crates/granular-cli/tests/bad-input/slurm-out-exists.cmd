# command: granular slurm good.toml --tasks 3 --out notarun
# error: notarun exists: the study needs a new directory (choose another --out)
