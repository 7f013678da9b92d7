# command: granular analyse run
# error: unrecognized subcommand 'analyse' (see granular --help)
