name: fuzz_seed
base:
  name: tiny
  calibration:
    frames: 1
seed: 3
seeds: 2
metrics: calibration
axes:
  camera.k1: [-0.1, -0.2]
  calibration.order: [1, 2, auto]
