# command: granular run other.toml --out run --resume
# error: run holds another study (its configuration or program version differ): choose another --out
