# command: granular merge shards/0 shards/1 shards/2
# error: the following required arguments were not provided: --out <DIR> (see granular --help)
