# command: granular run good.toml --threads many --out out
# error: invalid value 'many' for '--threads <N>': invalid digit found in string (see granular --help)
