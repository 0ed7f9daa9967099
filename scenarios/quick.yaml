# The paper's pipeline in about 13 s of simulated time, for tests, demos and CI: the same rig and
# grid, fewer frames per point, a 3 m loop instead of the 10 m route and no operator drive.
name: quick
seed: 7
keep_video: true   # hardware-path rehearsals replay its video (`track --video`): ~50 MB; --no-keep-video drops it
robot:
  radio:
    corrupt_probability: 0   # a clean link, so that tests can count the bad lines they inject
calibration:
  control_points: 4
  frames: 3
drive:
  start_mm: [500, 500]
  route_x_mm: [500, 1500, 1500, 500, 500]
  route_y_mm: [500, 500, 1000, 1000, 500]
  route_speed_m_s: 0.35
  operator_distance_m: 0
  tail_s: 0.5
