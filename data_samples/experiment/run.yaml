# Written by grainflow: an analytic punch flow (docs/compare.md), not a recording.
# Where the punch is in these punch-frame images (see docs/compare.md).
run:
  label: "experiment sample (analytic flow, synthetic frames)"
  origin_x_px: 269.5
  origin_y_px: 19.5
  start_penetration_mm: 0
  pixel_size_mm: 0.1
  fps: 2
  punch_speed_mm_s: 0.2
  punch_width_mm: 15
  friction: 0.4
