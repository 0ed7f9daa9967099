#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/base/pose2.hpp"

namespace navcal::core {

/// Differential-drive odometry parameters.
struct OdometryParameters {
  double left_radius_m = 0.035;   ///< left wheel radius, metres
  double right_radius_m = 0.035;  ///< right wheel radius, metres
  double track_m = 0.17;          ///< distance between the wheel contact points, metres
  double counts_per_rev = 200.0;  ///< encoder counts per wheel revolution (the paper: 200)
};

/// Cumulative encoder counts at one time.
struct EncoderSample {
  double t_s = 0.0;        ///< seconds
  std::int64_t left = 0;   ///< cumulative counts, left wheel
  std::int64_t right = 0;  ///< cumulative counts, right wheel
};

/// Dead reckoning from encoder counts (docs/method.md: d = (r_R phi_R + r_L phi_L) / 2,
/// dtheta = (r_R phi_R - r_L phi_L) / b), moving along the mid-step heading (second order).
/// One pose per sample, the first equal to `start`.
std::vector<Pose2> IntegrateEncoders(const std::vector<EncoderSample>& encoders, const OdometryParameters& params,
                                     const Pose2& start = {});

struct OdometryCalibrationConfig {
  double interval_s = 1.0;                ///< length of one calibration interval, seconds
  double min_total_rotation_rad = 6.283;  ///< the reference must turn at least this much in total
  double max_condition = 1e4;             ///< heading system refused above this condition number
  double min_distance_m = 0.5;            ///< the reference must travel at least this far, metres
  std::size_t min_intervals = 6;          ///< fewer intervals are refused
  // Position-only fit (one marker, no measured heading: CalibrateOdometryFromPositions).
  double window_s = 5.0;                ///< length of one re-anchored window, seconds (a few legs and turns)
  double min_window_extent_m = 0.1;     ///< windows whose marker path spans less are skipped, metres
  bool fit_marker_offset = true;        ///< also fit where the marker sits on the robot (seen in spins)
  double max_position_condition = 1e4;  ///< position system refused above this condition number
  /// Throws InputError naming the field and its bad value.
  void Validate() const;
};

/// Wheel radii and track with their covariance.
struct OdometryCalibration {
  OdometryParameters parameters;                         ///< fitted (counts_per_rev copied from the nominal)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of (r_L, r_R, b), square metres
  double left_radius_std_m = 0.0;
  double right_radius_std_m = 0.0;
  double track_std_m = 0.0;
  double e_d = 1.0;  ///< wheel-diameter ratio r_R / r_L (UMBmark E_d)
  double e_b = 1.0;  ///< track ratio b / b_nominal (UMBmark E_b)
  std::size_t intervals = 0;
  double total_rotation_rad = 0.0;  ///< sum of |heading change| over intervals
  double condition_number = 0.0;    ///< of the heading system (columns scaled)
  double heading_rms_rad = 0.0;     ///< heading residual RMS per interval
  double translation_rms_m = 0.0;   ///< displacement residual RMS per interval
  std::string method = "heading";   ///< "heading" (linear, needs a heading) or "positions" (one marker)
  Eigen::Vector2d marker_offset_m = Eigen::Vector2d::Zero();      ///< marker in the robot frame, metres
  Eigen::Vector2d marker_offset_std_m = Eigen::Vector2d::Zero();  ///< its standard deviation, metres
  double position_rms_m = 0.0;  ///< "positions": marker residual RMS after the per-window fit, metres
};

/// A calibration or the reason there is none (valid data can be unsuitable: no exception).
struct OdometryCalibrationOutcome {
  std::optional<OdometryCalibration> calibration;
  std::string message;  ///< why it was refused, empty on success
};

/// Censi et al. 2013 (and Antonelli 2005) linear least squares. With J21 = -r_L / b and
/// J22 = r_R / b, the reference heading change over an interval is J21 phi_L + J22 phi_R (phi:
/// wheel angles): linear in (J21, J22). Given J, the displacement in the interval's start frame
/// is b * c with c = sum (J22 phi_R - J21 phi_L) / 2 [cos theta_mid, sin theta_mid]: linear in b.
/// Then r_L = -J21 b, r_R = J22 b; the covariance by first-order propagation.
/// All vectors are paired per sample: encoders, floor positions and floor headings of the
/// reference (the reference must carry a heading: two LEDs or motion-derived).
OdometryCalibrationOutcome CalibrateOdometry(const std::vector<EncoderSample>& encoders,
                                             const std::vector<Eigen::Vector2d>& reference_position_m,
                                             const std::vector<double>& reference_heading_rad,
                                             const OdometryParameters& nominal,
                                             const OdometryCalibrationConfig& config = {});

/// Return-position error of one UMBmark square run: true final position minus the position the
/// odometry believes (about the start), metres.
struct UmbmarkRun {
  double error_x_m = 0.0;
  double error_y_m = 0.0;
};

struct UmbmarkResult {
  double alpha_rad = 0.0;     ///< type B (track) error angle
  double beta_rad = 0.0;      ///< type A (wheel diameter) error angle
  double e_d = 1.0;           ///< D_R / D_L
  double e_b = 1.0;           ///< b_actual / b_nominal
  double e_max_syst_m = 0.0;  ///< the larger distance of the two centres of gravity from the origin
  double cw_cg_x_m = 0.0, cw_cg_y_m = 0.0, ccw_cg_x_m = 0.0, ccw_cg_y_m = 0.0;
};

/// UMBmark (Borenstein & Feng 1996) for a square of side `side_m` driven clockwise and
/// counter-clockwise from the origin heading +x. Needs at least one run each way.
std::optional<UmbmarkResult> Umbmark(const std::vector<UmbmarkRun>& cw, const std::vector<UmbmarkRun>& ccw,
                                     double side_m, double track_m);

}  // namespace navcal::core
