# command: granular bench --projection --t-max 4 --phase-at 0
# error: --phase-at 0: need a finite time >= 1
