# The golden tracking run: data_samples/experiment/track.yaml on the region under the punch, 10 frames
# (small enough to commit: scripts/make_goldens.sh).
camera:   { pixel_size_mm: 0.1, fps: 2 }
punch:    { speed_mm_s: 0.2, width_mm: 15, align: none }
tracking: { diameter_px: 9 }
input:    { last: 9, roi: [170, 0, 200, 120] }
velocity: { frame_span: 3 }       # 10 frames: the paper's 15-frame span would leave no velocity
