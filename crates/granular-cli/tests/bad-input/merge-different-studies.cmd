# command: granular merge shards/0 foreign/1 shards/2 --out out
# error: shards/0 and foreign/1 belong to different studies (configurations differ: `seed = 5` vs `seed = 6`)
