# command: granular bench --projection --t-max 4 --phase-at inf
# error: --phase-at inf: need a finite time >= 1
