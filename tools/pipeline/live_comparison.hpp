#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "core/base/pose2.hpp"
#include "core/evaluation/alignment.hpp"
#include "core/evaluation/slope.hpp"

namespace navcal::tools {

/// How the running comparison places the odometry on the floor and measures its error.
struct LiveComparisonConfig {
  core::AlignmentConfig alignment;  ///< initial-segment fit, as the report's default
  double max_gap_s = 0.25;          ///< no camera interpolation across gaps longer than this, seconds
  double path_step_m = 0.01;        ///< path length in chords of at least this, metres (as core/drift)
  double min_distance_m = 0.5;      ///< a drift rate needs at least this much path, metres
};

/// The comparison so far, for the status line and the view.
struct LiveFigures {
  bool aligned = false;                ///< floor_from_odom is known (initial segment covered)
  std::optional<double> error_m;       ///< latest |odometry on the floor - camera|, metres
  std::optional<double> rate_m_per_m;  ///< drift slope so far (sum s e / sum s^2), metres per metre
  double distance_m = 0.0;             ///< camera path length at the paired samples, metres
  double max_error_m = 0.0;            ///< metres
};

/// A cheap running camera-vs-odometry comparison, updated per sample as data arrives: odometry
/// samples are paired with the camera position interpolated at their host time (no latency
/// correction: the final report does that), the odometry frame is fitted to the floor once the
/// initial segment is covered (core::AlignOdometry), then every paired sample adds its error to
/// the drift slope through the origin. The final figures come from core::EvaluateRecording.
class LiveComparison {
 public:
  explicit LiveComparison(LiveComparisonConfig config = {});

  /// A camera fix, host seconds (increasing), floor metres.
  void AddCamera(double t_s, const Eigen::Vector2d& point_in_floor_m);
  /// An odometry pose (odometry frame) received at host time t_s.
  void AddOdometry(double t_s, const core::Pose2& odom);

  const LiveFigures& figures() const { return figures_; }
  /// Odometry positions placed on the floor with the current alignment (empty before it), metres.
  const std::vector<Eigen::Vector2d>& odometry_in_floor() const { return odometry_in_floor_; }
  /// The fitted floor_from_odom, once aligned.
  const std::optional<core::Pose2>& floor_from_odom() const { return floor_from_odom_; }

 private:
  struct Pending {
    double t_s;
    core::Pose2 odom;
  };
  void Pair();
  void TryAlign();
  void Score(double t_s, const core::Pose2& odom, const Eigen::Vector2d& camera);
  std::optional<Eigen::Vector2d> CameraAt(double t_s) const;

  LiveComparisonConfig config_;
  std::vector<double> camera_t_;
  std::vector<Eigen::Vector2d> camera_p_;
  std::vector<Pending> pending_;  // odometry not yet bracketed by camera fixes
  // Paired samples kept until the alignment is fitted.
  std::vector<double> pair_t_;
  std::vector<core::Pose2> pair_odom_;
  std::vector<Eigen::Vector2d> pair_camera_;
  std::size_t last_align_attempt_ = 0;  // pairs at the last fit attempt
  std::optional<core::Pose2> floor_from_odom_;
  std::vector<Eigen::Vector2d> odometry_in_floor_;
  std::optional<Eigen::Vector2d> chord_end_;
  double chord_s_m_ = 0.0;
  core::SlopeSums slope_;  // the drift slope's sums (core's one definition)
  LiveFigures figures_;
};

}  // namespace navcal::tools
