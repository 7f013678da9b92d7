# command: granular bench --quick --phase-at 8
# error: --phase-at: only the projection takes phases, and --quick has none
