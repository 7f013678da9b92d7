# command: granular run shards --out out
# error: shards: cannot read: Is a directory (os error 21)
