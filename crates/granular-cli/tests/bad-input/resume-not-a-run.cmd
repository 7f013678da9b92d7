# command: granular run --resume notarun
# error: notarun is not a run directory (no readable manifest.json)
