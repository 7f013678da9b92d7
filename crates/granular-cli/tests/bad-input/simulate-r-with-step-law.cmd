# command: granular simulate --n 50 --t-max 4 --r 0.5
# error: --r is the constant law's restitution; --law step does not take it
