# The quick stagnation-zone scenario (issue 10): the tools/bench_friction_theta.sh slice (4,500 spheres of
# d = 1 mm in 60 × 36 × 3 mm, settled frictionless to a dense bed, μ = 0.4 between balls, ball–wall 0.2) with a
# punch face that neither slides nor rolls: ball_punch μ = 2 and rolling resistance η = 1 on the ball–punch pair
# only, as a face of glued spheres would hold them. With the flat μ = 0.4 face the spheres under it roll
# outwards and the punch acts as a smooth one: no zone (docs/BENCHMARKS.md, "Stagnation zone: factor studies").
# Measured (2026-12-17, one thread, loaded machine): 148 s CPU for 2 mm of travel; over the last third,
# 61 of ~700 spheres under the face stationary (f = 0.2), θ (area) 19° (11° / 23° at f = 0.1 / 0.3), against
# 11 spheres and 4° for the flat face. 15 mm/s keeps the inertial number at 1–2e-2.
box:       { length_mm: 60, height_mm: 36, thickness_mm: 3 }
punch:     { width_mm: 15, height_mm: 20, thickness_mm: 3, speed_mm_s: 15, travel_mm: 2 }
particles: { diameter_mm: 1, count: 4500 }
time:      { step: 1.25e-3, settle_time: 1.0 }
solver:    { tolerance: 1.0e-3, max_iterations: 400, overlap_recovery: 0.1 }
packing:   { target_fraction: 0.5, settle_friction: 0 }
materials: { ball_ball: 0.4, ball_punch: 2.0, ball_wall: 0.2, rolling: 0, punch_rolling: 1.0 }
output:    { every_steps: 50 }
run:       { seed: 1, threads: 1 }
