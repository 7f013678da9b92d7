# command: granular bench --quick --config good.toml
# error: --config: only the projection takes a study, and --quick has none
