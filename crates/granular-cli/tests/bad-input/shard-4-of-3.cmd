# command: granular run good.toml --shard 4/3 --out out
# error: --shard 4/3: the index must be below the count (shards are 0-based: 0/3 .. 2/3)
