# command: granular status notarun
# error: notarun is not a run directory (no readable manifest.json)
