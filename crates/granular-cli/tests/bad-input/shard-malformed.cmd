# command: granular run good.toml --shard 1-3 --out out
# error: --shard 1-3: expected I/N with 0 <= I < N, e.g. 0/4
