# command: granular bench --projection --config missing.toml
# error: missing.toml: cannot read: No such file or directory (os error 2)
