# command: granular bench --projection --preset paper --config good.toml
# error: --config and --preset: give one study, not both
