# The paper scale of `grainflow reproduce` (issue 10): the paper's box and bed (Viswanathan et al. 2015,
# Sec. 2.2: 233,069 spheres of d = 1 mm in 140 × 65 × 25 mm, walls and glass at μ = 0.4, a 35 mm punch over the
# full thickness, 15 mm of travel) with the standard scale's choices, so that the two scales differ only in size:
# the sticking face (ball_punch μ = 2, rolling resistance η = 1 on the ball–punch pair; a flat μ = 0.4 face
# forms no zone, docs/BENCHMARKS.md "Stagnation zone: factor studies"), 15 mm/s (inertial number 1–2e-2), step
# 1.25e-3 and settling 1.5 (both in the paper's rescaled time units, 31.645 per second: 40 µs and 47 ms),
# tolerance 1e-3 with at most 400 sweeps, a bed packed at 0.55 and settled frictionless. The literal paper
# settings (0.2 mm/s, step 1e-3) are in paper_full.yaml. 15 mm of travel is 25,316 steps; frames every 50
# steps (0.03 mm of travel), as in the standard scale.
box:       { length_mm: 140, height_mm: 65, thickness_mm: 25 }
punch:     { width_mm: 35, height_mm: 53, thickness_mm: 25, speed_mm_s: 15, travel_mm: 15 }
particles: { diameter_mm: 1, count: 233069 }
time:      { step: 1.25e-3, settle_time: 1.5 }
solver:    { tolerance: 1.0e-3, max_iterations: 400, overlap_recovery: 0.1 }
packing:   { target_fraction: 0.55, settle_friction: 0 }
materials: { ball_ball: 0.4, ball_punch: 2.0, ball_wall: 0.4, rolling: 0, punch_rolling: 1.0 }
output:    { every_steps: 50 }
run:       { seed: 1, threads: 1 }
