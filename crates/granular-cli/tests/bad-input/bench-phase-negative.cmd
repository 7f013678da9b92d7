# command: granular bench --projection --t-max 4 --phase-at -5
# error: --phase-at -5: need a finite time >= 1
