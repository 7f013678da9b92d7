# command: granular run good.toml --shard 0/5 --out out
# error: --shard 0/5: more shards than realizations (3): use at most 3 shards
