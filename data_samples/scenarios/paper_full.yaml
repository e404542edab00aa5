# The paper's full NSCD run (Viswanathan et al., Granular Matter 2015, Sec. 2.2): 233,069 steel spheres of
# d = 1 mm in a 140 x 65 x 25 mm box, a 35 x 53 x 25 mm flat punch at 0.2 mm/s pushed 15 mm into the free
# surface, mu = 0.4 for every pair, simulated in the paper's rescaled units (g = 10).
# Physical numbers throughout; `units.rescale: paper` maps them to the solver's units.
box:       { length_mm: 140, height_mm: 65, thickness_mm: 25 }
punch:     { width_mm: 35, height_mm: 53, thickness_mm: 25, speed_mm_s: 0.2, travel_mm: 15 }
particles: { diameter_mm: 1, count: 233069, density_kg_m3: 7850 }
materials: { ball_ball: 0.4, ball_punch: 0.4, ball_wall: 0.4 }
gravity:   { g_m_s2: 9.81 }
units:     { rescale: paper }
time:      { step: 1.0e-3, settle_time: 5 }
solver:    { tolerance: 1.0e-4, max_iterations: 1000 }
packing:   { target_fraction: 0.575, max_sweeps: 4000 }
output:    { every_steps: 5000 }
camera:    { pixel_size_mm: 0.06, fps: 50, field_of_view_mm: [120, 50], center_mm: [0, -10], frame: lab, view: glass }
run:       { seed: 1, threads: 0 }
