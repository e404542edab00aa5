# The mapping of data_samples/liggghts/punch.dump (made by in.punch) onto grainflow's conventions
# (docs/kinematics.md, "Foreign simulations"): `grainflow kinematics punch.dump -c foreign.yaml -o fields.h5`.
foreign:
  length_unit: m          # LIGGGHTS `units si`
  time_unit: s
  timestep: 1.0e-5        # in.punch's `timestep`: a dump has steps, not times
  punch: type             # the punch is the spheres of type 2 (moved by `fix move linear`)
  punch_type: 2
  origin_mm: [0, 0, 0]    # in.punch puts the punch's centre line at x = 0, the settled bed's top near y = 0
# The punch travels 0.5 mm between dumps: a stagnation window of 1 mm spans two frames.
stagnation:
  window_mm: 1.0
