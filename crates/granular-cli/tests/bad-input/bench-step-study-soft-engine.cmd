# command: granular bench --projection --preset paper --engine fast --engine soft
# error: --engine soft: case delta_0.001 of preset paper has law step r0=0.1 delta=0.001, and the soft engine runs only the soft law
