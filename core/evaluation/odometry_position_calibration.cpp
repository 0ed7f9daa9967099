#include "core/evaluation/odometry_position_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "core/base/angles.hpp"
#include "core/base/levenberg_marquardt.hpp"
#include "core/base/short_number.hpp"

namespace navcal::core {

namespace {

/// A fitted radius or track further than this factor from the nominal is refused as implausible.
constexpr double kPlausibleFactor = 1.5;

/// Samples [begin, end] of one window.
struct Window {
  std::size_t begin = 0;
  std::size_t end = 0;
};

/// The reduced problem. Parameters are ratios to the nominal, all of order 1 (so that one relative
/// Jacobian step and one condition number serve them all): r_L / r_L0, r_R / r_R0, b / b0 and, with
/// the marker offset, its x / b0, y / b0.
class PositionProblem {
 public:
  PositionProblem(const std::vector<EncoderSample>& encoders, const std::vector<Eigen::Vector2d>& positions,
                  std::vector<Window> windows, const OdometryParameters& nominal, bool fit_offset)
      : positions_(positions), windows_(std::move(windows)), fit_offset_(fit_offset) {
    scale_ = Eigen::VectorXd(fit_offset ? 5 : 3);
    scale_.head<3>() << nominal.left_radius_m, nominal.right_radius_m, nominal.track_m;
    if (fit_offset) scale_.tail<2>().setConstant(nominal.track_m);
    phi_l_.assign(encoders.size(), 0.0);
    phi_r_.assign(encoders.size(), 0.0);
    for (std::size_t i = 1; i < encoders.size(); ++i) {
      phi_l_[i] = kTwoPi * static_cast<double>(encoders[i].left - encoders[i - 1].left) / nominal.counts_per_rev;
      phi_r_[i] = kTwoPi * static_cast<double>(encoders[i].right - encoders[i - 1].right) / nominal.counts_per_rev;
    }
    for (const auto& w : windows_) {
      row_.push_back(rows_);
      rows_ += 2 * static_cast<Eigen::Index>(w.end - w.begin + 1);
    }
  }

  const Eigen::VectorXd& Scale() const { return scale_; }
  const std::vector<Window>& Windows() const { return windows_; }
  Eigen::Index WindowRow(std::size_t k) const { return row_[k]; }

  /// Stacked residuals (metres) of every window after its own rigid fit.
  Eigen::VectorXd Residuals(const Eigen::VectorXd& ratio) const {
    const Eigen::VectorXd x = ratio.cwiseProduct(scale_);
    const double rl = x(0), rr = x(1), b = x(2);
    const Eigen::Vector2d offset = fit_offset_ ? Eigen::Vector2d(x(3), x(4)) : Eigen::Vector2d::Zero();
    Eigen::VectorXd out(rows_);
    std::vector<Eigen::Vector2d> marker;
    for (std::size_t k = 0; k < windows_.size(); ++k) {
      const Window& w = windows_[k];
      marker.clear();
      double px = 0.0, py = 0.0, theta = 0.0;
      for (std::size_t i = w.begin; i <= w.end; ++i) {
        if (i > w.begin) {
          const double d = (rr * phi_r_[i] + rl * phi_l_[i]) / 2.0;
          const double dtheta = (rr * phi_r_[i] - rl * phi_l_[i]) / b;
          const double mid = theta + dtheta / 2.0;
          px += d * std::cos(mid);
          py += d * std::sin(mid);
          theta += dtheta;
        }
        const double c = std::cos(theta), s = std::sin(theta);
        marker.emplace_back(px + c * offset.x() - s * offset.y(), py + s * offset.x() + c * offset.y());
      }
      // Closed-form 2-D rigid fit of the dead-reckoned marker path onto the camera positions:
      // with centred points, the rotation angle is atan2(sum a x b, sum a . b).
      Eigen::Vector2d ma = Eigen::Vector2d::Zero(), mb = Eigen::Vector2d::Zero();
      for (std::size_t j = 0; j < marker.size(); ++j) ma += marker[j], mb += positions_[w.begin + j];
      ma /= static_cast<double>(marker.size());
      mb /= static_cast<double>(marker.size());
      double dot = 0.0, cross = 0.0;
      for (std::size_t j = 0; j < marker.size(); ++j) {
        const Eigen::Vector2d a = marker[j] - ma, bb = positions_[w.begin + j] - mb;
        dot += a.dot(bb);
        cross += a.x() * bb.y() - a.y() * bb.x();
      }
      const double angle = std::atan2(cross, dot);
      const double c = std::cos(angle), s = std::sin(angle);
      for (std::size_t j = 0; j < marker.size(); ++j) {
        const Eigen::Vector2d a = marker[j] - ma;
        const Eigen::Vector2d r =
            Eigen::Vector2d(c * a.x() - s * a.y(), s * a.x() + c * a.y()) + mb - positions_[w.begin + j];
        out.segment<2>(row_[k] + 2 * static_cast<Eigen::Index>(j)) = r;
      }
    }
    return out;
  }

 private:
  const std::vector<Eigen::Vector2d>& positions_;
  std::vector<Window> windows_;
  bool fit_offset_;
  Eigen::VectorXd scale_;
  std::vector<double> phi_l_, phi_r_;
  std::vector<Eigen::Index> row_;
  Eigen::Index rows_ = 0;
};

/// Windows of `window_s` whose camera positions span at least `min_extent_m` from their centroid.
std::vector<Window> CutWindows(const std::vector<EncoderSample>& encoders,
                               const std::vector<Eigen::Vector2d>& positions, const OdometryCalibrationConfig& config) {
  std::vector<Window> out;
  std::size_t begin = 0;
  for (std::size_t i = 1; i < encoders.size(); ++i) {
    if (encoders[i].t_s - encoders[begin].t_s < config.window_s && i + 1 < encoders.size()) continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (std::size_t j = begin; j <= i; ++j) mean += positions[j];
    mean /= static_cast<double>(i - begin + 1);
    double extent = 0.0;
    for (std::size_t j = begin; j <= i; ++j) extent = std::max(extent, (positions[j] - mean).norm());
    if (extent >= config.min_window_extent_m && i - begin >= 10) out.push_back({begin, i});
    begin = i;
  }
  return out;
}

/// Sum of |heading change| over intervals of `interval_s` inside the windows, by the nominal
/// parameters (per interval, not per sample: a single count is 6.5 mrad of heading jitter).
double TotalRotation(const std::vector<EncoderSample>& encoders, const std::vector<Window>& windows,
                     const OdometryParameters& nominal, double interval_s) {
  double total = 0.0;
  for (const auto& w : windows) {
    std::size_t a = w.begin;
    for (std::size_t i = w.begin + 1; i <= w.end; ++i) {
      if (encoders[i].t_s - encoders[a].t_s < interval_s && i < w.end) continue;
      const double phi_l = kTwoPi * static_cast<double>(encoders[i].left - encoders[a].left) / nominal.counts_per_rev;
      const double phi_r = kTwoPi * static_cast<double>(encoders[i].right - encoders[a].right) / nominal.counts_per_rev;
      total += std::abs(nominal.right_radius_m * phi_r - nominal.left_radius_m * phi_l) / nominal.track_m;
      a = i;
    }
  }
  return total;
}

}  // namespace

std::vector<Pose2> MarkerPoses(const std::vector<Pose2>& axle_poses, const Eigen::Vector2d& marker_offset_m) {
  std::vector<Pose2> out;
  out.reserve(axle_poses.size());
  for (const auto& p : axle_poses) out.push_back(p * Pose2{marker_offset_m.x(), marker_offset_m.y(), 0.0});
  return out;
}

// Variable projection (Golub & Pereyra 1973) over windows. For parameters x = (r_L, r_R, b, o),
// window k dead-reckons the axle poses q_i(x) from its first sample (the firmware's mid-step
// integration) and the marker m_i = t(q_i) + R(q_i) o. The window's floor pose is a nuisance:
// the rigid transform (R_k, t_k) minimising sum |R_k m_i + t_k - p_i|^2 is closed form, so the
// residual r_i(x) = R_k m_i + t_k - p_i depends on x alone. What remains in it is the shape of
// the path: leg lengths fix the mean radius, the curvature of straight legs r_R - r_L, the angle
// between the legs around a turn on the spot (r_R + r_L) / b, and the circle the marker draws in
// such a turn its offset. No heading is needed, and none derived from motion (which is noise
// in a spin). Minimised by Levenberg-Marquardt from the nominal. Covariance: residuals inside a
// window are correlated (wheel creep integrates), windows nearly independent, so the clustered
// sandwich H^-1 (sum_k g_k g_k^T) H^-1 K / (K - p), H = J^T J, g_k = J_k^T r_k.
OdometryCalibrationOutcome CalibrateOdometryFromPositions(const std::vector<EncoderSample>& encoders,
                                                          const std::vector<Eigen::Vector2d>& marker_position_m,
                                                          const OdometryParameters& nominal,
                                                          const OdometryCalibrationConfig& config) {
  OdometryCalibrationOutcome out;
  const std::size_t n = encoders.size();
  if (marker_position_m.size() != n || n < 2) {
    out.message = "odometry calibration needs paired encoder and marker position samples";
    return out;
  }
  double distance = 0.0;
  for (std::size_t i = 1; i < n; ++i) {
    const double phi_l = kTwoPi * static_cast<double>(encoders[i].left - encoders[i - 1].left) / nominal.counts_per_rev;
    const double phi_r =
        kTwoPi * static_cast<double>(encoders[i].right - encoders[i - 1].right) / nominal.counts_per_rev;
    distance += std::abs(nominal.right_radius_m * phi_r + nominal.left_radius_m * phi_l) / 2.0;
  }
  if (distance < config.min_distance_m) {
    out.message = "odometry calibration: the robot travelled " + ShortNumber(distance) + " m, need at least " +
                  ShortNumber(config.min_distance_m) + " m";
    return out;
  }
  std::vector<Window> windows = CutWindows(encoders, marker_position_m, config);
  const std::size_t p = config.fit_marker_offset ? 5 : 3;
  if (windows.size() < std::max(config.min_intervals, p + 1)) {
    out.message = "odometry calibration: " + std::to_string(windows.size()) + " windows of " +
                  ShortNumber(config.window_s) + " s with the marker moving at least " +
                  ShortNumber(config.min_window_extent_m) + " m, need at least " +
                  std::to_string(std::max(config.min_intervals, p + 1));
    return out;
  }
  const double rotation = TotalRotation(encoders, windows, nominal, config.interval_s);
  if (rotation < config.min_total_rotation_rad) {
    out.message = "odometry calibration refused: too little rotation (the robot turns " + ShortNumber(rotation) +
                  " rad in total, need " + ShortNumber(config.min_total_rotation_rad) +
                  " rad): drive turns, in both directions, so that the track can be told from the radii";
    return out;
  }

  const PositionProblem problem(encoders, marker_position_m, std::move(windows), nominal, config.fit_marker_offset);
  const ResidualFunction f = [&problem](const Eigen::VectorXd& x) { return problem.Residuals(x); };
  // Conditioning at the nominal, with unit-norm columns (scale-free), before any iteration.
  Eigen::VectorXd initial = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(p));
  if (config.fit_marker_offset) initial.tail<2>().setZero();
  {
    const Eigen::MatrixXd j0 = NumericalJacobian(f, initial, 1e-6);
    const Eigen::VectorXd norms = j0.colwise().norm();
    if (norms.minCoeff() <= 0.0) {
      out.message = "odometry calibration refused: the marker positions do not depend on every parameter";
      return out;
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j0 * norms.cwiseInverse().asDiagonal());
    const double cond =
        svd.singularValues()(0) / std::max(svd.singularValues()(svd.singularValues().size() - 1), 1e-300);
    if (cond > config.max_position_condition) {
      out.message = "odometry calibration refused: too little rotation relative to straight driving (condition " +
                    ShortNumber(cond) + " > " + ShortNumber(config.max_position_condition) + ")";
      return out;
    }
  }
  const LevenbergMarquardtResult lm = SolveLevenbergMarquardt(f, initial);
  const Eigen::VectorXd x = lm.parameters.cwiseProduct(problem.Scale());
  if (!lm.parameters.allFinite() || !(x(0) > nominal.left_radius_m / kPlausibleFactor) ||
      !(x(0) < nominal.left_radius_m * kPlausibleFactor) || !(x(1) > nominal.right_radius_m / kPlausibleFactor) ||
      !(x(1) < nominal.right_radius_m * kPlausibleFactor) || !(x(2) > nominal.track_m / kPlausibleFactor) ||
      !(x(2) < nominal.track_m * kPlausibleFactor)) {
    out.message = "odometry calibration refused: the fit gives implausible radii or track (" + ShortNumber(x(0) * 1e3) +
                  ", " + ShortNumber(x(1) * 1e3) + ", " + ShortNumber(x(2) * 1e3) + " mm; wrong encoder signs?)";
    return out;
  }

  // Window-clustered sandwich covariance, in the ratio parameters, then to metres.
  const Eigen::MatrixXd& jac = lm.jacobian;
  const Eigen::MatrixXd h = jac.transpose() * jac;
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
  const auto& ws = problem.Windows();
  for (std::size_t k = 0; k < ws.size(); ++k) {
    const Eigen::Index row = problem.WindowRow(k), rows = 2 * static_cast<Eigen::Index>(ws[k].end - ws[k].begin + 1);
    const Eigen::VectorXd g = jac.middleRows(row, rows).transpose() * lm.residuals.segment(row, rows);
    meat += g * g.transpose();
  }
  const double clusters = static_cast<double>(ws.size());
  const Eigen::MatrixXd h_inv = h.ldlt().solve(Eigen::MatrixXd::Identity(h.rows(), h.cols()));
  const Eigen::MatrixXd cov_ratio = h_inv * meat * h_inv * (clusters / (clusters - static_cast<double>(p)));
  const Eigen::MatrixXd cov = problem.Scale().asDiagonal() * cov_ratio * problem.Scale().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jac * jac.colwise().norm().cwiseInverse().asDiagonal());

  OdometryCalibration cal;
  cal.method = "positions";
  cal.parameters = nominal;
  cal.parameters.left_radius_m = x(0);
  cal.parameters.right_radius_m = x(1);
  cal.parameters.track_m = x(2);
  cal.covariance = cov.topLeftCorner<3, 3>();
  cal.left_radius_std_m = std::sqrt(cov(0, 0));
  cal.right_radius_std_m = std::sqrt(cov(1, 1));
  cal.track_std_m = std::sqrt(cov(2, 2));
  if (config.fit_marker_offset) {
    cal.marker_offset_m = x.tail<2>();
    cal.marker_offset_std_m = Eigen::Vector2d(std::sqrt(cov(3, 3)), std::sqrt(cov(4, 4)));
  }
  cal.e_d = x(1) / x(0);
  cal.e_b = x(2) / nominal.track_m;
  cal.intervals = ws.size();
  cal.total_rotation_rad = rotation;
  cal.condition_number =
      svd.singularValues()(0) / std::max(svd.singularValues()(svd.singularValues().size() - 1), 1e-300);
  cal.position_rms_m = std::sqrt(lm.cost / static_cast<double>(lm.residuals.size() / 2));
  cal.translation_rms_m = cal.position_rms_m;
  out.calibration = cal;
  return out;
}

}  // namespace navcal::core
