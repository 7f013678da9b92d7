# command: granular simulate --n 100 --t-max 4 --engine runs
# error: --engine: the runs engine was retired: use ghost (the same pass-through picture, faster) or hybrid (the default)
