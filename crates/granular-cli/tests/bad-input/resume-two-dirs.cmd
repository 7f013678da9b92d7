# command: granular run --resume run --out shards/0
# error: --resume run and --out shards/0 name different directories
