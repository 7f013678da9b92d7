# command: granular simulate --n 100 --t-max 4 --engine warp
# error: --engine: unknown engine 'warp' (expected reference, heap, fast, ghost, hybrid or soft)
