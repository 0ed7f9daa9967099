# The navcal command: main() and one subcommand a file (parse, call, write). Built as
# build/tools/navcal, where the docs, tests and checks expect it.
add_executable(navcal)
target_sources(navcal PRIVATE
  main.cpp
  cmd_run.cpp
  cmd_simulate.cpp
  cmd_calibrate.cpp
  cmd_map.cpp
  cmd_detect.cpp
  cmd_evaluate.cpp
  cmd_convert.cpp
  cmd_bench.cpp
  cmd_replay_telemetry.cpp
  cmd_track.cpp
  cmd_capture_points.cpp
  cmd_render_frame.cpp
  cmd_sweep.cpp
)
navcal_include_root(navcal tools/commands)
target_link_libraries(navcal PRIVATE navcal_pipeline navcal_sweep navcal_synthetic navcal_io navcal_report
                                     CLI11::CLI11 fmt::fmt Threads::Threads)
set_target_properties(navcal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools)
navcal_set_warnings(navcal)
