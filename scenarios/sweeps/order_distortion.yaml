# Polynomial order against lens distortion on the paper rig: which order maps the 10 control
# points best for a mild, the paper-like and a strong barrel lens, and does navcal's own choice
# (auto: by leave-one-out error) find it? Calibration procedure only.
#   navcal sweep scenarios/sweeps/order_distortion.yaml --out sweeps/order_distortion
name: order_distortion
scenario: ../paper_2017.yaml
seed: 1
seeds: 3
metrics: calibration
axes:
  camera.k1: [-0.1, -0.2, -0.3]
  calibration.order: [1, 2, 3, 4, 5, auto]
