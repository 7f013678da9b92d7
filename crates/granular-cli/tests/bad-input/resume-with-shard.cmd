# command: granular run --resume run --shard 0/3
# error: --resume DIR continues the run with its own configuration and shard: drop --shard (or give the CONFIG too)
