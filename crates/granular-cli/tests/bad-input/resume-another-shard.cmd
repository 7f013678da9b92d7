# command: granular run good.toml --shard 1/3 --out shards/0 --resume
# error: shards/0 holds shard 0/3, not shard 1/3: choose another --out
