# navcal_core: everything that also runs on real hardware. Eigen and OpenCV, and FFmpeg's libraries
# (which OpenCV's video I/O uses anyway) for writing lossless recordings.
add_library(navcal_core STATIC)
target_sources(navcal_core PRIVATE
  # foundation
  atomic_file.cpp
  csv.cpp
  telemetry_protocol.cpp
)
target_sources(navcal_core PRIVATE
  # calibration: pixel -> floor
  floor_calibration.cpp
  floor_polynomial.cpp
  levenberg_marquardt.cpp
  radial_floor_model.cpp
  reference_table.cpp
)
target_sources(navcal_core PRIVATE
  # detection and tracking
  glare_mask.cpp
  marker_detector.cpp
  frame_sources.cpp
  marker_tracker.cpp
  track_csv.cpp
)
target_sources(navcal_core PRIVATE
  # evaluation: sync, alignment, drift, odometry calibration
  camera_track.cpp
  alignment.cpp
  allan.cpp
  clock_sync.cpp
  drift.cpp
  evaluation.cpp
  odometry_calibration.cpp
  odometry_position_calibration.cpp
  trajectory.cpp
)
target_sources(navcal_core PRIVATE
  # recordings and telemetry sources
  line_assembler.cpp
  lossless_video.cpp
  recording.cpp
  telemetry_log.cpp
)
target_include_directories(navcal_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(navcal_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS})
target_link_libraries(navcal_core PRIVATE PkgConfig::FFmpeg)  # lossless_video.cpp only
navcal_set_warnings(navcal_core)
