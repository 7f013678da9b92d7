# command: granular simulate --n 100 --t-max 4 --delta -1
# error: --delta = -1 is out of range: delta >= 0, finite
