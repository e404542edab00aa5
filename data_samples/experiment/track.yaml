# Tracking config matching these frames: grainflow track frames -c track.yaml -o tracks.h5
camera: { pixel_size_mm: 0.1, fps: 2 }
punch: { speed_mm_s: 0.2, width_mm: 15, align: none }
tracking: { diameter_px: 9 }
