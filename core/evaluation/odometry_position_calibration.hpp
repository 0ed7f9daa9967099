#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/base/pose2.hpp"
#include "core/evaluation/odometry_calibration.hpp"

namespace navcal::core {

/// Wheel radii, track and (optionally) the marker's place on the robot from encoder counts
/// against marker positions alone: one LED, no measured heading (docs/evaluation.md, section 5).
/// The run is cut into windows of `config.window_s`; in each the encoders are dead-reckoned from
/// the window start, and the unknown floor pose of that start is removed by a closed-form 2-D
/// rigid fit to the camera positions; Levenberg-Marquardt minimises the remaining position
/// residuals over (r_L, r_R, b[, marker x, y]). The covariance is the window-clustered sandwich
/// (residuals inside a window are correlated; windows are not). `encoders` and
/// `marker_position_m` are paired per sample (floor frame, metres). Refuses, with a message, when
/// the data turns too little, when the system is ill-conditioned or the fit is implausible.
OdometryCalibrationOutcome CalibrateOdometryFromPositions(const std::vector<EncoderSample>& encoders,
                                                          const std::vector<Eigen::Vector2d>& marker_position_m,
                                                          const OdometryParameters& nominal,
                                                          const OdometryCalibrationConfig& config = {});

/// Where a marker `marker_offset_m` (robot frame: x forward, y left, metres) sits for each
/// axle pose; headings are kept.
std::vector<Pose2> MarkerPoses(const std::vector<Pose2>& axle_poses, const Eigen::Vector2d& marker_offset_m);

}  // namespace navcal::core
