# command: granular simulate --n 1 --t-max 4
# error: --n 1: need 2 <= n <= 100000000
