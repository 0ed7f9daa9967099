include(GoogleTest)

# One precompiled header for every test program (GoogleTest, nlohmann/json and the standard library,
# all in /usr/include): built once by this host and reused (most test files are small, and these
# headers were most of their compile time).
if(NAVCAL_PCH)
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_pch_host.cpp CONTENT "")
  add_library(navcal_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch_host.cpp)
  target_link_libraries(navcal_test_pch PRIVATE GTest::gtest nlohmann_json::nlohmann_json)
  target_compile_definitions(navcal_test_pch PRIVATE NAVCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                     NAVCAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  navcal_set_warnings(navcal_test_pch)
  navcal_precompile_headers(navcal_test_pch <gtest/gtest.h> <nlohmann/json.hpp>)
endif()

# navcal_add_test(NAME SOURCES... LIBS ... [LABELS ...]): one GoogleTest executable, each test
# registered with CTest (with the labels, e.g. `long`: `ctest -LE long` leaves those out).
function(navcal_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  navcal_include_root(${name} tests)  # tests/*/ helpers
  target_compile_definitions(${name} PRIVATE NAVCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             NAVCAL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  navcal_set_warnings(${name})
  if(NAVCAL_PCH)
    target_precompile_headers(${name} REUSE_FROM navcal_test_pch)
  endif()
  set(properties TIMEOUT 600)
  if(ARG_LABELS)
    list(APPEND properties LABELS ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

navcal_add_test(core_foundation_test
  SOURCES core/csv_test.cpp core/telemetry_protocol_test.cpp core/input_ranges_test.cpp
  LIBS navcal_core)
navcal_add_test(core_calibration_test
  SOURCES core/floor_calibration_test.cpp core/floor_model_selection_test.cpp core/radial_floor_model_test.cpp
          core/levenberg_marquardt_test.cpp core/floor_to_pixel_test.cpp core/reference_table_test.cpp
          core/floor_model_draws_test.cpp core/real_lens_calibration_test.cpp core/model_stacking_test.cpp
  LIBS navcal_core opencv_calib3d)
navcal_add_test(sim_scenario_test
  SOURCES sim/scenario_test.cpp sim/random_test.cpp sim/scenario_sweep_keys_test.cpp sim/config_validate_test.cpp
          sim/scenario_robots_test.cpp
  LIBS navcal_sim)
navcal_add_test(core_telemetry_log_test
  SOURCES core/telemetry_log_test.cpp
  LIBS navcal_core)
navcal_add_test(core_marker_detector_test
  SOURCES core/marker_detector_test.cpp core/marker_tracker_test.cpp core/marker_frames.cpp
          core/marker_frames_test.cpp
  LIBS navcal_core navcal_synthetic)
# The same tests on the detector's portable scan: its own copy of marker_detector.cpp, compiled with
# NAVCAL_SCALAR_SCAN, takes the place of navcal_core's (CI runs the fallback without a second build).
navcal_add_test(core_marker_detector_scalar_test
  SOURCES core/marker_detector_test.cpp core/marker_tracker_test.cpp core/marker_frames.cpp
          core/marker_frames_test.cpp ${PROJECT_SOURCE_DIR}/core/detection/marker_detector.cpp
  LIBS navcal_core navcal_synthetic)
target_compile_definitions(core_marker_detector_scalar_test PRIVATE NAVCAL_SCALAR_SCAN)
navcal_add_test(core_frame_sources_test
  SOURCES core/frame_sources_test.cpp
  LIBS navcal_core)
navcal_add_test(sim_lens_test
  SOURCES sim/lens_test.cpp
  LIBS navcal_sim opencv_calib3d)
navcal_add_test(sim_camera_test
  SOURCES sim/camera_test.cpp sim/frame_render_test.cpp sim/group_camera_test.cpp
  LIBS navcal_sim)
navcal_add_test(core_evaluation_test
  SOURCES core/trajectory_test.cpp core/clock_sync_test.cpp core/alignment_test.cpp core/drift_test.cpp
          core/odometry_calibration_test.cpp core/odometry_position_calibration_test.cpp core/allan_test.cpp
          core/evaluation_test.cpp core/trajectory_evaluation_test.cpp core/camera_track_test.cpp
  LIBS navcal_core)
# Robots in a group: which track is which robot, LED height parallax.
navcal_add_test(core_group_test
  SOURCES core/robot_association_test.cpp core/led_height_test.cpp
  LIBS navcal_core)
navcal_add_test(core_trajectory_files_test
  SOURCES core/trajectory_files_test.cpp core/mcap_test.cpp
  LIBS navcal_core PkgConfig::Zstd PkgConfig::Lz4)
navcal_add_test(sim_robot_test
  SOURCES sim/robot_simulation_test.cpp sim/imu_test.cpp sim/radio_test.cpp sim/firmware_test.cpp
          sim/robot_config_test.cpp sim/motor_test.cpp sim/drivers_test.cpp sim/robot_group_test.cpp
  LIBS navcal_sim)
navcal_add_test(tools_telemetry_sources_test
  SOURCES tools/telemetry_sources_test.cpp
  LIBS navcal_io util)
add_dependencies(tools_telemetry_sources_test navcal)
navcal_add_test(core_recording_test
  SOURCES core/recording_test.cpp
  LIBS navcal_core)
navcal_add_test(tools_report_html_test
  SOURCES tools/report_html_test.cpp
  LIBS navcal_pipeline fmt::fmt)
navcal_add_test(tools_track_test
  SOURCES tools/track_test.cpp
  LIBS navcal_pipeline navcal_synthetic util)
add_dependencies(tools_track_test navcal)

# End to end: navcal detect --images on independent frames from tests/core/marker_frames.
navcal_add_test(tools_detect_test
  SOURCES tools/detect_images_test.cpp core/marker_frames.cpp
  LIBS navcal_core)
add_dependencies(tools_detect_test navcal)

# End to end: navcal run on the quick scenario, then evaluate on its recording.
navcal_add_test(tools_run_test
  SOURCES tools/run_test.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(tools_run_test navcal)
navcal_add_test(tools_group_run_test
  SOURCES tools/group_run_test.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(tools_group_run_test navcal)
navcal_add_test(tools_evaluate_files_test
  SOURCES tools/evaluate_files_test.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(tools_evaluate_files_test navcal)

# The Slurm round trip (tests/slurm/round_trip.sh): a private single-node Slurm cluster (own munged,
# slurmctld, slurmd, ports and state in a temporary folder) runs an emitted sweep; the merged
# results must equal a local run's. Exit 77 (skipped) only where slurmd cannot run.
add_test(NAME slurm_round_trip
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/round_trip.sh $<TARGET_FILE:navcal>
          ${PROJECT_SOURCE_DIR}/tests/slurm/round_trip_sweep.yaml)
set_tests_properties(slurm_round_trip PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 600 RESOURCE_LOCK navcal_slurm LABELS slurm)

# Tuning sweeps: the sweep file, then navcal sweep / sweep-job / sweep-merge end to end.
navcal_add_test(tools_sweep_test
  SOURCES tools/sweep_spec_test.cpp tools/sweep_test.cpp
  LIBS navcal_sweep)
add_dependencies(tools_sweep_test navcal)
add_subdirectory(layout)
add_subdirectory(fuzz)

# CALIB.yaml read as a user hands it over (ranges of docs/reliability.md).
navcal_add_test(tools_io_test
  SOURCES tools/calibration_file_test.cpp
  LIBS navcal_io)

# The launcher and navcal-all: one command table, every subcommand handed over.
navcal_add_test(tools_launcher_test
  SOURCES tools/launcher_test.cpp
  LIBS)
add_dependencies(tools_launcher_test navcal)

# Fault tests (docs/reliability.md): kill -9 at seeded moments, a full disk (a tmpfs mounted in a
# private mount namespace: root; skipped where mounting is not permitted), a UDP flood.
navcal_add_test(tools_fault_test
  SOURCES tools/fault_test.cpp
  LIBS navcal_io navcal_core fmt::fmt nlohmann_json::nlohmann_json)
add_dependencies(tools_fault_test navcal)
# The drift under radio loss, frame drops, latency and jitter: whole simulated runs, about a minute.
# Label `long`: the sanitizer run leaves it out (scripts/run-tests.sh), so that build does not make it.
if(NOT NAVCAL_SANITIZE)
  navcal_add_test(tools_fault_drift_test
    SOURCES tools/fault_drift_test.cpp
    LIBS fmt::fmt nlohmann_json::nlohmann_json
    LABELS long)
  add_dependencies(tools_fault_drift_test navcal)
endif()

# The benchmarks (Google Benchmark: detection, calibration, physics, camera, drive, video) and the
# fixture maker: run by hand, not CTest tests. Timed in Release only, so the sanitizer build, which
# is there to run the tests, leaves them out.
if(NOT NAVCAL_SANITIZE)
  add_executable(detect_bench bench/detect_bench.cpp)
  target_link_libraries(detect_bench PRIVATE navcal_core navcal_synthetic benchmark::benchmark)
  navcal_set_warnings(detect_bench)
  add_executable(calibration_bench bench/calibration_bench.cpp)
  target_link_libraries(calibration_bench PRIVATE navcal_core benchmark::benchmark)
  navcal_set_warnings(calibration_bench)
  # Writes tests/fixtures/opencv_chessboard_corners.csv from OpenCV's sample chessboard photographs
  # (Debian's opencv-doc; not a CTest test, run by hand: see the file's comment).
  add_executable(make_chessboard_fixture fixtures/make_chessboard_fixture.cpp)
  target_link_libraries(make_chessboard_fixture PRIVATE opencv_calib3d opencv_imgcodecs opencv_imgproc)
  navcal_set_warnings(make_chessboard_fixture)
  add_executable(physics_bench bench/physics_bench.cpp)
  target_link_libraries(physics_bench PRIVATE navcal_sim benchmark::benchmark)
  navcal_set_warnings(physics_bench)
  add_executable(camera_bench bench/camera_bench.cpp)
  target_link_libraries(camera_bench PRIVATE navcal_sim benchmark::benchmark)
  navcal_set_warnings(camera_bench)
  add_executable(drive_bench bench/drive_bench.cpp)
  target_link_libraries(drive_bench PRIVATE navcal_sim benchmark::benchmark)
  target_compile_definitions(drive_bench PRIVATE NAVCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  navcal_set_warnings(drive_bench)
  add_executable(video_bench bench/video_bench.cpp)
  target_link_libraries(video_bench PRIVATE navcal_sim benchmark::benchmark)
  navcal_set_warnings(video_bench)
endif()
