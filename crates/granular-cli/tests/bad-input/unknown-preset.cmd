# command: granular run --preset huge --out out
# error: unknown preset 'huge' (presets: quick, paper, study, deep, crossover, chi, chi-tabulated, universality, finite-size)
