# command: granular bench --projection --preset chi
# error: preset chi: case soft_chi_0.2_delta_0.01 has the soft law, which the projection does not time (it times event-driven engines by collisions)
