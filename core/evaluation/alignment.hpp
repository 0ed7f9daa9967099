#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/base/pose2.hpp"

namespace navcal::core {

/// How the odometry frame is placed on the floor before errors are measured.
enum class AlignmentMethod {
  kKnownStart,      ///< floor_from_odom from the reference pose at the first sample
  kInitialSegment,  ///< SE(2) least-squares fit over the first seconds / metres (the report's default)
  kWholePath,       ///< SE(2) fit over the whole run: hides drift, diagnostic only
  kNone,            ///< identity: the estimate is already in the floor frame (another tracker)
};
const char* AlignmentMethodName(AlignmentMethod method);

struct AlignmentConfig {
  AlignmentMethod method = AlignmentMethod::kInitialSegment;  ///< what the drift figures use
  double initial_s = 3.0;                                     ///< kInitialSegment: fit at least this long, seconds
  double initial_m = 0.3;      ///< kInitialSegment: and until the reference is this far from its start, metres
  double min_extent_m = 0.05;  ///< a fit whose points span less than this is refused (rotation unknown)
  bool with_scale = false;     ///< 3-D inputs: the whole-path alignment also fits a scale (monocular estimates)
  /// Throws InputError naming the field and its bad value.
  void Validate() const;
};

/// A fitted floor_from_odom with its quality.
struct Alignment {
  Pose2 floor_from_odom;  ///< maps odometry-frame points to the floor
  AlignmentMethod method = AlignmentMethod::kInitialSegment;
  std::size_t points = 0;   ///< pairs the fit used
  double fit_span_s = 0.0;  ///< time span of the pairs used, seconds
  double rms_m = 0.0;       ///< residual RMS over the pairs used, metres
};

/// 2-D Kabsch / Umeyama without scale: the rotation R and translation t minimising
/// sum |R a_i + t - b_i|^2, with S = diag(1, det U det V) so that R is a proper rotation.
/// Returns b_from_a; nullopt when fewer than 2 pairs or the points of `a` span less than
/// `min_extent_m`. Optional `rms_m` receives the residual RMS.
std::optional<Pose2> FitRigid2D(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                                double min_extent_m = 1e-6, double* rms_m = nullptr);

/// b = scale * rotation * a + translation, with the fit's residual RMS.
struct Similarity3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< metres
  double scale = 1.0;
  double rms_m = 0.0;  ///< residual RMS over the pairs, metres
  Eigen::Vector3d operator()(const Eigen::Vector3d& a) const { return scale * (rotation * a) + translation; }
};

/// Umeyama (1991) in 3-D: the rotation, translation and (with `with_scale`) scale minimising
/// sum |s R a_i + t - b_i|^2, R proper. nullopt when fewer than 3 pairs or the points of `a`
/// span less than `min_extent_m`.
std::optional<Similarity3> FitSimilarity3D(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                                           bool with_scale, double min_extent_m = 1e-6);

/// Aligns an odometry track to the reference. All vectors are sample-paired (same times):
/// `t_s` times, `odom` odometry poses, `reference` floor positions, `reference_heading` floor
/// headings (may be empty: kKnownStart then needs one). nullopt with `why` when impossible; for
/// kInitialSegment on paired samples spanning less than initial_s, `why` is "too short to align:
/// N s of track, needs M".
std::optional<Alignment> AlignOdometry(const std::vector<double>& t_s, const std::vector<Pose2>& odom,
                                       const std::vector<Eigen::Vector2d>& reference,
                                       const std::vector<double>& reference_heading, const AlignmentConfig& config,
                                       std::string* why = nullptr);

}  // namespace navcal::core
