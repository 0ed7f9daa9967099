# The Slurm round trip's sweep (tests/slurm/round_trip.sh): 4 calibration-only jobs on the quick
# scenario, two lenses by two orders (a fixed one and navcal's own choice), so that the test is short.
name: slurm_round_trip
scenario: ../../scenarios/quick.yaml
seed: 5
seeds: 1
metrics: calibration
axes:
  camera.k1: [-0.1, -0.3]
  calibration.order: [2, auto]
