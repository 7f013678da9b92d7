# command: granular simulate --n -5
# error: invalid value '-5' for '--n <N>': expected a whole number >= 0 (see granular --help)
