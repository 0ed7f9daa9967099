# navcal_sim: the simulated world. Only world.cpp includes Box2D, only renderer.cpp OSMesa.
add_library(navcal_sim STATIC)
target_sources(navcal_sim PRIVATE
  # scenario files
  config_reader.cpp
  random.cpp
  scenario.cpp
)
target_sources(navcal_sim PRIVATE
  # robot: physics, drive train, firmware, radio, drivers
  robot_config.cpp
  world.cpp
  motor.cpp
  encoder.cpp
  imu.cpp
  firmware.cpp
  radio.cpp
  drivers.cpp
  robot_simulation.cpp
)
target_sources(navcal_sim PRIVATE
  # camera: lens, renderer, scene, sensor
  camera.cpp
  camera_config.cpp
  camera_model.cpp
  lens.cpp
  renderer.cpp
  scene.cpp
  sensor.cpp
  static_render_file.cpp
)
target_sources(navcal_sim PRIVATE
  # experiment: the simulated procedure end to end
  experiment.cpp
  experiment_config.cpp
)
target_link_libraries(navcal_sim PUBLIC navcal_core yaml-cpp PRIVATE box2d::box2d PkgConfig::OSMesa)
navcal_set_warnings(navcal_sim)
# The sensor's read-out loop vectorises only if sqrt need not set errno (nothing reads it).
set_source_files_properties(sensor.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
