# command: granular run missing.toml --out out
# error: missing.toml: cannot read: No such file or directory (os error 2)
