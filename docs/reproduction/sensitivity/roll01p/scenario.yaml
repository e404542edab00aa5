box:       { length_mm: 45, height_mm: 30, thickness_mm: 5, periodic_z: true }
punch:     { width_mm: 15, height_mm: 20, thickness_mm: 5, speed_mm_s: 15, travel_mm: 2.0 }
particles: { diameter_mm: 1, count: 5200 }
time:      { step: 1.25e-3, settle_time: 1.5 }
solver:    { tolerance: 1.0e-3, max_iterations: 400, overlap_recovery: 0.1 }
packing:   { target_fraction: 0.55, settle_friction: 0 }
materials: { ball_ball: 0.4, ball_punch: 2.0, ball_wall: 0.4, rolling: 0.1, punch_rolling: 1.0 }
output:    { every_steps: 50 }
run:       { seed: 1, threads: 1 }
