# Detector threshold against glare on the paper rig: how bright may the lamps' reflections get
# before a fixed threshold (or the automatic one) loses the LED or takes glare for it? Each job is
# the calibration procedure only (18 reference and 10 control points, 10 frames each).
#   navcal sweep scenarios/sweeps/threshold_glare.yaml --out sweeps/threshold_glare
name: threshold_glare
scenario: ../paper_2017.yaml
seed: 1
seeds: 3
metrics: calibration
axes:
  detector.threshold: [auto, 140, 180, 220, 250]
  scene.glare_level: [1, 3, 6, 10]
