base: {}
axes:
  calibration.grid: [6x3, 8x5]
  detector.threshold: [auto, 200]
