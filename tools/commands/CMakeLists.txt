# The navcal command, as two executables in build/tools/ (where the docs, tests and checks expect
# them):
#   navcal      the launcher: --help, --version, calibrate and map in-process, linked with
#               --as-needed so that it loads none of the video, window or simulator libraries;
#               every other subcommand is exec'd, arguments unchanged, as navcal-all.
#   navcal-all  every subcommand (main.cpp), one cmd_*.cpp each: parse, call, write.
add_library(navcal_commands_light OBJECT
  command_line.cpp
  cmd_calibrate.cpp
  cmd_map.cpp
)
navcal_include_root(navcal_commands_light tools/commands)
target_link_libraries(navcal_commands_light PUBLIC navcal_core navcal_io navcal_report CLI11::CLI11)
navcal_set_warnings(navcal_commands_light)
navcal_precompile_headers(navcal_commands_light <CLI/CLI.hpp> <nlohmann/json.hpp> <Eigen/Core>)

add_executable(navcal-all)
target_sources(navcal-all PRIVATE
  main.cpp
  cmd_run.cpp
  cmd_simulate.cpp
  cmd_detect.cpp
  cmd_evaluate.cpp
  cmd_convert.cpp
  cmd_bench.cpp
  cmd_replay_telemetry.cpp
  cmd_track.cpp
  cmd_capture_points.cpp
  cmd_render_frame.cpp
  cmd_sweep.cpp
  frame_source_flags.cpp
)
target_link_libraries(navcal-all PRIVATE navcal_commands_light navcal_pipeline navcal_sweep navcal_synthetic
                                         fmt::fmt Threads::Threads)
set_target_properties(navcal-all PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
navcal_set_warnings(navcal-all)
navcal_precompile_headers(navcal-all <CLI/CLI.hpp> <nlohmann/json.hpp> <fmt/format.h> <Eigen/Core> <opencv2/core/mat.hpp>)

add_executable(navcal launcher.cpp)
target_link_libraries(navcal PRIVATE navcal_commands_light)
target_link_options(navcal PRIVATE LINKER:--as-needed)
set_target_properties(navcal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
add_dependencies(navcal navcal-all)  # building navcal builds the whole command
navcal_set_warnings(navcal)
