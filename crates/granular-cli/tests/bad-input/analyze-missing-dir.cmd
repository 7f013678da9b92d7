# command: granular analyze nowhere
# error: nowhere does not exist
