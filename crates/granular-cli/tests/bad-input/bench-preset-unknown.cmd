# command: granular bench --projection --preset nope
# error: unknown preset 'nope' (presets: quick, paper, study, chi, chi-tabulated)
