# A thin slice for tests and the demo: 3,000 spheres of d = 1 mm between the glass and a back wall 3 mm
# behind it, a 15 mm punch pushed 2 mm into the bed. The punch is 100x faster than the paper's 0.2 mm/s so the
# run takes about two minutes of CPU, not days; the flow stays quasi-static (inertial number ~1e-2). The solver
# tolerance 1e-3 keeps it fast; the step 1.25e-3 with overlap_recovery 0.1 holds the interpenetration below
# 1e-3 d (measured 4.0e-4 d; at step 2e-3 it reached 1.0e-3 d, docs/nscd.md); use tolerance 1e-4 for production.
box:       { length_mm: 60, height_mm: 30, thickness_mm: 3 }
punch:     { width_mm: 15, height_mm: 20, thickness_mm: 3, speed_mm_s: 20, travel_mm: 2 }
particles: { diameter_mm: 1, count: 3000, density_kg_m3: 7850 }
materials: { ball_ball: 0.4, ball_punch: 0.4, ball_wall: 0.4 }
gravity:   { g_m_s2: 9.81 }
units:     { rescale: paper }
time:      { step: 1.25e-3, settle_time: 1.0 }
solver:    { tolerance: 1.0e-3, max_iterations: 500, overlap_recovery: 0.1 }
packing:   { target_fraction: 0.50, max_sweeps: 4000 }
output:    { every_steps: 80 }
camera:    { pixel_size_mm: 0.06, fps: 50, field_of_view_mm: [54, 24], center_mm: [0, -10], frame: lab, view: glass }
run:       { seed: 1, threads: 0 }
