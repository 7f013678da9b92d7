# command: granular run good.toml --out notarun
# error: notarun exists and is not a run directory
