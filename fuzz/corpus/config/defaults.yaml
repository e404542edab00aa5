camera:   { pixel_size_mm: 0.06, fps: 50 }
punch:    { speed_mm_s: 0.2, width_mm: 35, align: none }
tracking: { diameter_px: 15, memory: 3, first: 0, roi: [0, 0, 10, 10], look: {} }
