# Three robots in one view (issue 15): each with a two-LED marker (a 5 mm main LED on the axle
# midpoint, a 3 mm LED 90 mm ahead of it: the heading), at LED heights 0.10, 0.15 and 0.20 m,
# with their own wheel errors, clocks and radios, on routes that cross inside the paper's field,
# then a short operator drive each in its own part of the field. Robot 1 (robots[0]) is the
# calibration robot: the floor is calibrated at its LED height, 0.15 m; the others wait outside
# the view meanwhile.
name: group_3
seed: 315
keep_video: false
robot:
  body:
    # The axle 40 mm behind the box centre (casters in front), so that both LEDs sit 60 mm inside
    # the top's edges: an LED within ~30 mm of an edge is pulled by the step from the dark top to
    # the floor (up to 0.5 px, tests/sim/group_camera_test.cpp).
    axle_offset_x_m: -0.04
    second_led_offset_m: [0.09, 0.0]
calibration:
  frames: 5
drive:
  route_speed_m_s: 0.3
  operator_distance_m: 5
  operator_max_speed_m_s: 0.3
robots:
  # One loop for all, 4.74 m with right-angle corners only, that crosses itself in the middle of
  # the field: (330, 865) right to (1915, 865), up to 1259, left to 1115, down through the middle
  # to 472, left to 330, up to 865. Each robot starts a third of the loop (1.58 m) behind the one
  # before it and drives the loop twice (9.5 m), so that the crossing is passed by one robot at a
  # time, at least 0.77 m (2.6 s) after the one before; then each drives 5 m in its own third of
  # the field.
  - id: 1
    body: {led_height_m: 0.15, height_m: 0.15}
    wheels: {e_d: 1.0012, e_b: 1.004, radius_scale: 1.0}
    drive:
      start_mm: [630, 865]
      start_heading_deg: 0
      route_x_mm: [1915, 1915, 1115, 1115, 330, 330, 1915, 1915, 1115, 1115, 330, 330, 630]
      route_y_mm: [865, 1259, 1259, 472, 472, 865, 865, 1259, 1259, 472, 472, 865, 865]
      operator_area_mm: [250, 250, 650, 1380]
  - id: 2
    body: {led_height_m: 0.10, height_m: 0.10}
    wheels: {e_d: 0.9985, e_b: 0.997, radius_scale: 1.002}
    clock: {offset_s: 3.2, drift_ppm: -25}
    drive:
      start_mm: [1915, 1161]
      start_heading_deg: 90
      route_x_mm: [1915, 1115, 1115, 330, 330, 1915, 1915, 1115, 1115, 330, 330, 1915, 1915]
      route_y_mm: [1259, 1259, 472, 472, 865, 865, 1259, 1259, 472, 472, 865, 865, 1161]
      operator_area_mm: [1580, 250, 1980, 1380]
  - id: 3
    body: {led_height_m: 0.20, height_m: 0.20}
    wheels: {e_d: 1.0005, e_b: 1.008, radius_scale: 0.998}
    clock: {offset_s: 12.9, drift_ppm: 55}
    drive:
      start_mm: [1115, 575]
      start_heading_deg: -90
      route_x_mm: [1115, 330, 330, 1915, 1915, 1115, 1115, 330, 330, 1915, 1915, 1115, 1115]
      route_y_mm: [472, 472, 865, 865, 1259, 1259, 472, 472, 865, 865, 1259, 1259, 575]
      operator_area_mm: [950, 250, 1280, 1380]
detector:
  max_size_px: 120
tracker:
  max_markers: 3
  pair: {enabled: true, key: size, min_distance_px: 10, max_distance_px: 45}
