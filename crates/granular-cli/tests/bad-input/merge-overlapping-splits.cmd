# command: granular merge shards/0 half/0 --out out
# error: realization 0 of case delta_0.01 is in both shards/0 and half/0: each shard once
