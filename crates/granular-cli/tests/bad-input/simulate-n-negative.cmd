# command: granular simulate --n -5
# error: invalid value '-5' for '--n <N>': invalid digit found in string (see granular --help)
