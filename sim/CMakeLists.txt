# navcal_sim: the simulated world. Only robot/world.cpp includes Box2D, only camera/renderer.cpp OSMesa.
add_library(navcal_sim STATIC)
target_sources(navcal_sim PRIVATE
  # scenario files
  scenario/config_reader.cpp
  base/random.cpp
  scenario/scenario.cpp
  scenario/scenario_sections.cpp
)
target_sources(navcal_sim PRIVATE
  # robot: physics, drive train, firmware, radio, drivers
  robot/robot_config.cpp
  robot/world.cpp
  robot/motor.cpp
  robot/encoder.cpp
  robot/imu.cpp
  robot/firmware.cpp
  robot/radio.cpp
  robot/drivers.cpp
  robot/robot_simulation.cpp
  robot/robot_group.cpp
)
target_sources(navcal_sim PRIVATE
  # camera: lens, renderer, scene, sensor
  camera/camera.cpp
  camera/camera_config.cpp
  camera/camera_model.cpp
  camera/frame_render_queue.cpp
  camera/lens.cpp
  camera/renderer.cpp
  camera/scene.cpp
  camera/sensor.cpp
  camera/static_render_file.cpp
)
target_sources(navcal_sim PRIVATE
  # experiment: the simulated procedure end to end
  scenario/experiment.cpp
  scenario/experiment_config.cpp
)
navcal_include_root(navcal_sim sim)
target_link_libraries(navcal_sim PUBLIC navcal_core yaml-cpp PRIVATE box2d::box2d PkgConfig::OSMesa Threads::Threads)
navcal_set_warnings(navcal_sim)
navcal_precompile_headers(navcal_sim <Eigen/Core> <opencv2/core/mat.hpp> <yaml-cpp/yaml.h>)
# The sensor's read-out loop vectorises only if sqrt need not set errno (nothing reads it).
# (GCC takes no precompiled header made without that flag.)
set_source_files_properties(camera/sensor.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno SKIP_PRECOMPILE_HEADERS ON)
# renderer.cpp defines GL_GLEXT_PROTOTYPES before it includes GL: it is compiled on its own.
set_source_files_properties(camera/renderer.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
