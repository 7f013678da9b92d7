# command: granular merge shards/0 shards/1 copy0 shards/2 --out out
# error: realization 0 of case delta_0.01 is in both shards/0 and copy0: each shard once
