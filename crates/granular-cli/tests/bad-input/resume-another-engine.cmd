# command: granular run reference.toml --shard 1/3 --out shards/1 --resume
# error: shards/1 holds another study (engine hybrid vs reference): choose another --out
