# command: granular merge shards/0 engine/1 shards/2 --out out
# error: shards/0 and engine/1 belong to different studies (engine hybrid vs reference)
