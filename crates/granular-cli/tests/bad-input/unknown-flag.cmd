# command: granular run good.toml --outdir out
# error: unexpected argument '--outdir' found (see granular --help)
