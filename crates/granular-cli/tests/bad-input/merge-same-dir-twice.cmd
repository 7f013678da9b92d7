# command: granular merge shards/0 shards/1 shards/2 shards/1 --out out
# error: shards/1 is given twice
