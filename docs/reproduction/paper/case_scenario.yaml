box: {length_mm: 140, height_mm: 65, thickness_mm: 25}
punch: {width_mm: 35, height_mm: 53, thickness_mm: 25, speed_mm_s: 15, travel_mm: 1}
particles: {diameter_mm: 1, count: 233069}
time: {step: 1.25e-3, settle_time: 1.5}
solver: {tolerance: 1.0e-3, max_iterations: 400, overlap_recovery: 0.1}
packing: {target_fraction: 0.55, settle_friction: 0}
materials: {ball_ball: 0.4, ball_punch: 2.0, ball_wall: 0.4, rolling: 0, punch_rolling: 1.0}
output: {every_steps: 50}
run: {seed: 1, threads: 1}
