# command: granular run --resume nowhere
# error: nowhere does not exist
