# command: granular merge shards/0 notarun --out out
# error: notarun is not a run directory (no readable manifest.json)
