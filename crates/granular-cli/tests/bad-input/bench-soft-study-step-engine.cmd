# command: granular bench --projection --preset chi --engine fast
# error: --engine fast: case soft_chi_0.2_delta_0.01 of preset chi has the soft law, which only the soft engine runs
