# The micro scenario run long enough to be watched while it runs (docs/nscd.md, "Watching a run"): the punch
# travels 3 mm, a frame every 10 steps, about 300 frames in a few seconds, so that a reader polling the running
# sim.h5 sees its frame count grow many times (tests/pipeline/test_watch.cpp, tests/python/test_watch.py).
box:       { length_mm: 12, height_mm: 10, thickness_mm: 2 }
punch:     { width_mm: 4, height_mm: 6, thickness_mm: 2, speed_mm_s: 15, travel_mm: 3 }
particles: { diameter_mm: 1, count: 150 }
time:      { step: 2.0e-3, settle_time: 0.1 }
solver:    { tolerance: 1.0e-3, max_iterations: 100 }
packing:   { target_fraction: 0.45 }
output:    { every_steps: 10 }
run:       { seed: 3 }
