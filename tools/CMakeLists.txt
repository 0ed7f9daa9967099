# navcal_tools: what the subcommands share (file formats that need yaml-cpp or JSON, reports).
add_library(navcal_tools STATIC)
target_sources(navcal_tools PRIVATE
  # shared by subcommands
  calibration_file.cpp
  calibration_report.cpp
  recording_evaluation.cpp
  simulation_run.cpp
  evaluation_json.cpp
  telemetry_sources.cpp
  live_tracking.cpp
  plots.cpp
  report_html.cpp
  # tuning sweeps
  sweep_spec.cpp
  sweep_job.cpp
  sweep_runner.cpp
  sweep_results.cpp
  sweep_summary.cpp
  sweep_slurm.cpp
)
target_include_directories(navcal_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(navcal_tools PUBLIC navcal_core navcal_sim yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
target_link_libraries(navcal_tools PRIVATE navcal_asio Threads::Threads)
navcal_set_warnings(navcal_tools)

# The navcal command: one subcommand per file.
add_executable(navcal)
target_sources(navcal PRIVATE
  main.cpp
  cmd_run.cpp
  cmd_simulate.cpp
  cmd_calibrate.cpp
  cmd_map.cpp
  cmd_detect.cpp
  cmd_evaluate.cpp
  cmd_bench.cpp
  ${PROJECT_SOURCE_DIR}/tests/core/synthetic_led.cpp  # bench frames: the tests' LED generator
  cmd_replay_telemetry.cpp
  cmd_track.cpp
  cmd_capture_points.cpp
  cmd_render_frame.cpp
  cmd_sweep.cpp
)
target_link_libraries(navcal PRIVATE navcal_tools CLI11::CLI11 Threads::Threads)
navcal_set_warnings(navcal)
