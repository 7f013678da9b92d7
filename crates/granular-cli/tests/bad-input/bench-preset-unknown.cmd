# command: granular bench --projection --preset nope
# error: unknown preset 'nope' (presets: quick, paper, study, deep, crossover, chi, chi-tabulated, universality, finite-size)
