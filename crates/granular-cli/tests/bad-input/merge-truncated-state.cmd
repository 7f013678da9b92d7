# command: granular merge shards/0 shards/1 truncated --out out
# error: truncated/state/delta_0.01.acc: accumulator file is truncated ({...} of {...} bytes)
