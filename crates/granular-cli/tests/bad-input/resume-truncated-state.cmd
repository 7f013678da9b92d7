# command: granular run --resume truncated
# error: truncated/state/delta_0.01.acc: accumulator file is truncated ({...} of {...} bytes)
