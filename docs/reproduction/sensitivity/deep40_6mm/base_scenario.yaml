# The standard stagnation-zone scenario (issue 10): a slab of an infinitely thick bed, periodic along z over
# 5 mm (no glass, no back wall: no wall friction and no layering against flat faces), 5,200 spheres of
# d = 1 mm in a 45 mm wide box, packed at 0.55 and settled frictionless for 1.5 time units to a dense bed
# (solid fraction 0.62–0.63 under the punch), μ = 0.4 between balls and on the floor and side walls, and a
# 15 mm punch face that neither slides nor rolls (ball_punch μ = 2, rolling resistance η = 1 on the ball–punch
# pair only; with the flat μ = 0.4 face the spheres under it roll outwards and no zone forms:
# docs/BENCHMARKS.md, "Stagnation zone: factor studies"). 15 mm/s keeps the inertial number at 1–2e-2.
# Measured (2026-12-17, one thread, loaded machine): 281 s CPU for 2 mm of travel (indentation about 110 s per mm);
# over the last third, 154 of ~1,280 spheres under the face stationary (f = 0.2), θ (area) 26° (14° / 32° at
# f = 0.1 / 0.3); seed 2: 129 stationary, 22°. `grainflow reproduce --scale standard` runs it over 6 mm of
# travel (θ(Y) towards its limit; about 11 min CPU of indentation per case), the study's case scenarios derived
# from this file (docs/reproduce.md).
box:       { length_mm: 45, height_mm: 40, thickness_mm: 5, periodic_z: true }
punch:     { width_mm: 15, height_mm: 20, thickness_mm: 5, speed_mm_s: 15, travel_mm: 6.0 }
particles: { diameter_mm: 1, count: 6900 }
time:      { step: 1.25e-3, settle_time: 1.5 }
solver:    { tolerance: 1.0e-3, max_iterations: 400, overlap_recovery: 0.1 }
packing:   { target_fraction: 0.55, settle_friction: 0 }
materials: { ball_ball: 0.4, ball_punch: 2.0, ball_wall: 0.4, rolling: 0, punch_rolling: 1.0 }
output:    { every_steps: 50 }
run:       { seed: 1, threads: 1 }
