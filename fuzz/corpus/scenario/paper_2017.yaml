# The source experiment (Caspian Journal "Control and High Technologies", 2017, no. 1):
# a 640 x 480 webcam 2644 mm above a 2230 x 1630 mm field, an LED on a 200 x 200 x 150 mm robot,
# 18 reference points on a 6 x 3 grid and 10 control points, a 10 m route and a long operator
# drive. Every value not stated here is the default of its section (scenarios/README.md), and
# those defaults are this rig.
name: paper_2017
seed: 2017
calibration:
  reference_x_mm: [330, 647, 964, 1281, 1598, 1915]
  reference_y_mm: [472, 890, 1259]
  control_points: 10
  tape_sigma_mm: 1.0      # laser rangefinder, +-2 mm
  frames: 10              # averaged marker pixel per point
  model: auto             # polynomial orders 1..8 and the radial model, by leave-one-out error
drive:
  start_mm: [330, 472]
  start_heading_deg: 0
  # The 10 m route (the paper's Fig. 4): around the grid and through its middle row.
  route_x_mm: [330, 1915, 1915, 330, 330, 1915, 1915, 330, 330]
  route_y_mm: [472, 472, 1259, 1259, 890, 890, 472, 472, 1259]
  route_speed_m_s: 0.3
  operator_distance_m: 30   # the long operator drive (Fig. 5)
  operator_max_speed_m_s: 0.35
