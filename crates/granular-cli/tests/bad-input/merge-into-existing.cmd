# command: granular merge shards/0 shards/1 shards/2 --out run
# error: run exists: merge writes a new run directory (choose another --out)
