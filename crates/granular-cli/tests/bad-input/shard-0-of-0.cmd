# command: granular run good.toml --shard 0/0 --out out
# error: --shard 0/0: the count must be at least 1
