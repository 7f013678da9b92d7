//! Ballistic aggregation (the sticky gas, `r0 = 0`, `delta = 0`): to be written.
