# command: granular bench --phase-at 0.5
# error: --phase-at 0.5: need a finite time >= 1
