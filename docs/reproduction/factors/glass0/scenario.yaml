box:       { length_mm: 60, height_mm: 36, thickness_mm: 3 }
punch:     { width_mm: 15, height_mm: 20, thickness_mm: 3, speed_mm_s: 15, travel_mm: 3 }
particles: { diameter_mm: 1, count: 4500 }
time:      { step: 1.25e-3, settle_time: 1.0 }
solver:    { tolerance: 1.0e-3, max_iterations: 400, overlap_recovery: 0.1 }
packing:   { target_fraction: 0.5, settle_friction: 0 }
materials: { ball_ball: 0.4, ball_punch: 0.4, ball_wall: 0.2, ball_glass: 0, rolling: 0 }
output:    { every_steps: 50 }
run:       { seed: 1, threads: 1 }
