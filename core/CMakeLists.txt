# navcal_core: everything that also runs on real hardware, one folder a concept. Eigen and OpenCV;
# FFmpeg's libraries (which OpenCV's video I/O uses anyway) for writing lossless recordings.
# Its users include "core/<group>/<file>.hpp"; core itself includes nothing of sim/ or tools/.
add_library(navcal_core STATIC)
target_sources(navcal_core PRIVATE
  # base: errors, poses, CSV, atomic files, the solver
  base/atomic_file.cpp
  base/csv.cpp
  base/levenberg_marquardt.cpp
)
target_sources(navcal_core PRIVATE
  # calibration: pixel -> floor
  calibration/floor_calibration.cpp
  calibration/floor_model_draws.cpp
  calibration/model_stacking.cpp
  calibration/floor_polynomial.cpp
  calibration/floor_to_pixel.cpp
  calibration/radial_floor_model.cpp
  calibration/reference_table.cpp
)
target_sources(navcal_core PRIVATE
  # detection: LED markers in a frame, tracks over frames
  detection/glare_mask.cpp
  detection/marker_detector.cpp
  detection/marker_tracker.cpp
)
if(NAVCAL_SCALAR_SCAN)
  set_source_files_properties(detection/marker_detector.cpp PROPERTIES COMPILE_DEFINITIONS NAVCAL_SCALAR_SCAN)
endif()
target_sources(navcal_core PRIVATE
  # evaluation: camera track, sync, alignment, drift, odometry calibration
  evaluation/calibration_share.cpp
  evaluation/camera_track.cpp
  evaluation/alignment.cpp
  evaluation/allan.cpp
  evaluation/clock_sync.cpp
  evaluation/drift.cpp
  evaluation/evaluation.cpp
  evaluation/led_height.cpp
  evaluation/motion_plane.cpp
  evaluation/odometry_calibration.cpp
  evaluation/odometry_position_calibration.cpp
  evaluation/robot_association.cpp
  evaluation/trajectory.cpp
)
target_sources(navcal_core PRIVATE
  # telemetry: the line protocol, reassembly, the log
  telemetry/line_assembler.cpp
  telemetry/telemetry_log.cpp
  telemetry/telemetry_protocol.cpp
)
target_sources(navcal_core PRIVATE
  # io: frame sources, recordings, lossless video, track files
  io/frame_sources.cpp
  io/lossless_video.cpp
  io/recording.cpp
  io/track_csv.cpp
)
target_sources(navcal_core PRIVATE
  # trajectory: trajectory files from other tools (TUM, KITTI, CSV, MCAP bags with CDR messages)
  trajectory/cdr.cpp
  trajectory/chunk_compression.cpp
  trajectory/csv_format.cpp
  trajectory/kitti_format.cpp
  trajectory/mcap_format.cpp
  trajectory/mcap_reader.cpp
  trajectory/mcap_trajectory.cpp
  trajectory/mcap_writer.cpp
  trajectory/pose_track.cpp
  trajectory/ros_pose_messages.cpp
  trajectory/text_lines.cpp
  trajectory/trajectory_file.cpp
  trajectory/tum_format.cpp
)
navcal_include_root(navcal_core core)
target_link_libraries(navcal_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS})
target_link_libraries(navcal_core PRIVATE PkgConfig::FFmpeg)  # io/lossless_video.cpp; frame_sources.cpp quiets its log
target_link_libraries(navcal_core PRIVATE PkgConfig::Zstd PkgConfig::Lz4)  # trajectory/chunk_compression.cpp only
navcal_set_warnings(navcal_core)
navcal_precompile_headers(navcal_core <Eigen/Core> <opencv2/core/mat.hpp>)
# core_marker_detector_scalar_test links its own copy of marker_detector.cpp in place of this one,
# which works only while this one is an object of its own in the archive (not in a unity batch).
set_source_files_properties(detection/marker_detector.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
