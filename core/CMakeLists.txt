# navcal_core: everything that also runs on real hardware. Eigen and OpenCV only.
add_library(navcal_core STATIC)
target_sources(navcal_core PRIVATE
  # foundation
  atomic_file.cpp
  csv.cpp
  telemetry_protocol.cpp
)
target_sources(navcal_core PRIVATE
  # calibration: pixel -> floor
)
target_sources(navcal_core PRIVATE
  # detection and tracking
)
target_sources(navcal_core PRIVATE
  # evaluation: sync, alignment, drift, odometry calibration
)
target_sources(navcal_core PRIVATE
  # recordings and telemetry sources
)
target_include_directories(navcal_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(navcal_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS})
navcal_set_warnings(navcal_core)
