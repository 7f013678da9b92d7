# command: granular run good.toml --threads many --out out
# error: invalid value 'many' for '--threads <N>': expected a whole number >= 0 (see granular --help)
