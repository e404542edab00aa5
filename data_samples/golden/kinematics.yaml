# Kinematics of the golden tracks (data_samples/golden/tracks.csv, the experiment sample's frames): the camera
# and punch of data_samples/experiment/run.yaml (punch_bottom_px in the ROI of golden/track.yaml), the demo's stagnation windows.
camera:     { pixel_size_mm: 0.1, fps: 2 }
punch:      { speed_mm_s: 0.2, width_mm: 15 }
geometry:   { punch_bottom_px: [99.5, 19.5], frame: punch }
stagnation: { window_mm: 0.5, windows: 2 }
velocity:   { frame_span: 3 }
