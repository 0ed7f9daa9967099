# libFuzzer targets, one per parser (docs/reliability.md). Configure a build of their own with
# clang-14 and NAVCAL_FUZZ=ON (scripts/fuzz.sh does): every navcal library is then compiled with
# coverage, ASan and UBSan, and each target is linked with libFuzzer's main.
function(navcal_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  navcal_include_root(${name} fuzz)
  navcal_set_warnings(${name})
endfunction()

navcal_add_fuzz_target(telemetry_line_fuzz LIBS navcal_core)
navcal_add_fuzz_target(reference_table_fuzz LIBS navcal_core)
navcal_add_fuzz_target(calibration_file_fuzz LIBS navcal_io)
navcal_add_fuzz_target(scenario_fuzz LIBS navcal_sim)
navcal_add_fuzz_target(trajectory_fuzz LIBS navcal_core)
navcal_add_fuzz_target(frames_csv_fuzz LIBS navcal_core)
navcal_add_fuzz_target(meta_yaml_fuzz LIBS navcal_pipeline)
navcal_add_fuzz_target(track_csv_fuzz LIBS navcal_core)
navcal_add_fuzz_target(recording_detections_fuzz LIBS navcal_core)
navcal_add_fuzz_target(sweep_file_fuzz LIBS navcal_sweep_spec)
navcal_add_fuzz_target(mcap_fuzz LIBS navcal_core)
