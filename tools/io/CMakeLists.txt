# navcal_io: where data enters and leaves on hardware and in files that need yaml-cpp or Asio.
add_library(navcal_io STATIC)
target_sources(navcal_io PRIVATE
  calibration_file.cpp
  frame_source_options.cpp
  telemetry_sources.cpp
)
navcal_include_root(navcal_io tools/io)
target_link_libraries(navcal_io PUBLIC navcal_core PRIVATE yaml-cpp navcal_asio Threads::Threads)
navcal_set_warnings(navcal_io)
