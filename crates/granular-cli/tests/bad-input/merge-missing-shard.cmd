# command: granular merge shards/0 shards/2 --out out
# error: realization 1 of case delta_0.01 is in none of the directories: 2 of 3 present (shard 1/3 is missing)
