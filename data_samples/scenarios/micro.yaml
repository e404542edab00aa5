# The smallest punch test worth running: 150 spheres of d = 1 mm in a 12 x 10 x 2 mm box, a 4 mm punch pushed
# 0.5 mm in at 15 mm/s, a frame every 50 steps. A few seconds; for examples and tests
# (docs/examples/python_example.py; tests/support/nscd_scenarios.hpp holds the same for the C++ tests).
box:       { length_mm: 12, height_mm: 10, thickness_mm: 2 }
punch:     { width_mm: 4, height_mm: 6, thickness_mm: 2, speed_mm_s: 15, travel_mm: 0.5 }
particles: { diameter_mm: 1, count: 150 }
time:      { step: 2.0e-3, settle_time: 0.1 }
solver:    { tolerance: 1.0e-3, max_iterations: 100 }
packing:   { target_fraction: 0.45 }
output:    { every_steps: 50 }
run:       { seed: 5, threads: 1 }
