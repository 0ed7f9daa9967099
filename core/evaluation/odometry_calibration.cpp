#include "core/evaluation/odometry_calibration.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include "core/base/angles.hpp"
#include "core/base/error.hpp"
#include "core/base/short_number.hpp"

namespace navcal::core {

namespace {

/// Wheel angle increments (radians) between two samples.
std::pair<double, double> WheelAngles(const EncoderSample& a, const EncoderSample& b, double counts_per_rev) {
  return {kTwoPi * static_cast<double>(b.left - a.left) / counts_per_rev,
          kTwoPi * static_cast<double>(b.right - a.right) / counts_per_rev};
}

}  // namespace

std::vector<Pose2> IntegrateEncoders(const std::vector<EncoderSample>& encoders, const OdometryParameters& params,
                                     const Pose2& start) {
  std::vector<Pose2> out;
  out.reserve(encoders.size());
  if (encoders.empty()) return out;
  Pose2 p = start;
  double theta = start.theta_rad;  // unwrapped while integrating
  out.push_back(p);
  for (std::size_t i = 1; i < encoders.size(); ++i) {
    const auto [phi_l, phi_r] = WheelAngles(encoders[i - 1], encoders[i], params.counts_per_rev);
    const double d = (params.right_radius_m * phi_r + params.left_radius_m * phi_l) / 2.0;
    const double dtheta = (params.right_radius_m * phi_r - params.left_radius_m * phi_l) / params.track_m;
    const double mid = theta + dtheta / 2.0;
    p.x_m += d * std::cos(mid);
    p.y_m += d * std::sin(mid);
    theta += dtheta;
    p.theta_rad = WrapAngle(theta);
    out.push_back(p);
  }
  return out;
}

void OdometryCalibrationConfig::Validate() const {
  const auto check = [](const char* field, double value, double lo) {
    if (!(value >= lo) || !std::isfinite(value))
      throw InputError(std::string("odometry_calibration ") + field + ": " + std::to_string(value) +
                       " is out of range (at least " + std::to_string(lo) + ")");
  };
  check("interval_s", interval_s, 1e-6);
  check("min_total_rotation_rad", min_total_rotation_rad, 0.0);
  check("max_condition", max_condition, 1.0);
  check("min_distance_m", min_distance_m, 0.0);
  check("window_s", window_s, 1e-6);
  check("min_window_extent_m", min_window_extent_m, 0.0);
  check("max_position_condition", max_position_condition, 1.0);
}

OdometryCalibrationOutcome CalibrateOdometry(const std::vector<EncoderSample>& encoders,
                                             const std::vector<Eigen::Vector2d>& reference_position_m,
                                             const std::vector<double>& reference_heading_rad,
                                             const OdometryParameters& nominal,
                                             const OdometryCalibrationConfig& config) {
  OdometryCalibrationOutcome out;
  const std::size_t n = encoders.size();
  if (reference_position_m.size() != n || reference_heading_rad.size() != n || n < 2) {
    out.message = "odometry calibration needs paired encoder and reference samples with a heading";
    return out;
  }
  // Unwrapped reference heading and path length.
  std::vector<double> heading(n);
  double distance = 0.0;
  heading[0] = reference_heading_rad[0];
  for (std::size_t i = 1; i < n; ++i) {
    heading[i] = heading[i - 1] + WrapAngle(reference_heading_rad[i] - reference_heading_rad[i - 1]);
    distance += (reference_position_m[i] - reference_position_m[i - 1]).norm();
  }
  // Interval boundaries every interval_s.
  std::vector<std::size_t> cuts{0};
  for (std::size_t i = 1; i < n; ++i)
    if (encoders[i].t_s - encoders[cuts.back()].t_s >= config.interval_s) cuts.push_back(i);
  const std::size_t m = cuts.size() - 1;
  if (m < config.min_intervals) {
    out.message = "odometry calibration: " + std::to_string(m) + " intervals of " + ShortNumber(config.interval_s) +
                  " s, need at least " + std::to_string(config.min_intervals);
    return out;
  }
  if (distance < config.min_distance_m) {
    out.message = "odometry calibration: the robot travelled " + ShortNumber(distance) + " m, need at least " +
                  ShortNumber(config.min_distance_m) + " m";
    return out;
  }
  // Step 1: heading. Rows [Phi_L, Phi_R], right-hand side the reference heading change.
  Eigen::MatrixXd a(m, 2);
  Eigen::VectorXd y(m);
  double rotation = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const auto [phi_l, phi_r] = WheelAngles(encoders[cuts[k]], encoders[cuts[k + 1]], nominal.counts_per_rev);
    a(k, 0) = phi_l;
    a(k, 1) = phi_r;
    y(k) = heading[cuts[k + 1]] - heading[cuts[k]];
    rotation += std::abs(y(k));
  }
  if (rotation < config.min_total_rotation_rad) {
    out.message = "odometry calibration refused: too little rotation (the reference turns " + ShortNumber(rotation) +
                  " rad in total, need " + ShortNumber(config.min_total_rotation_rad) +
                  " rad): drive turns, in both directions, so that the track can be told from the radii";
    return out;
  }
  // Condition number with unit-norm columns (scale-free).
  const Eigen::Vector2d scale(a.col(0).norm(), a.col(1).norm());
  if (scale.minCoeff() <= 0.0) {
    out.message = "odometry calibration refused: one wheel never turned";
    return out;
  }
  const Eigen::MatrixXd as = a * scale.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(as);
  const double cond = svd.singularValues()(0) / std::max(svd.singularValues()(1), 1e-300);
  if (cond > config.max_condition) {
    out.message = "odometry calibration refused: too little rotation relative to straight driving (condition " +
                  ShortNumber(cond) + " > " + ShortNumber(config.max_condition) + ")";
    return out;
  }
  const Eigen::Matrix2d ata = a.transpose() * a;
  const Eigen::Vector2d j = ata.ldlt().solve(a.transpose() * y);
  const Eigen::VectorXd res_h = y - a * j;
  const double var_h = res_h.squaredNorm() / static_cast<double>(std::max<std::size_t>(1, m - 2));
  const Eigen::Matrix2d cov_j = var_h * ata.inverse();
  const double j21 = j(0), j22 = j(1);

  // Step 2: track. The modelled displacement per unit track, in the interval's start frame.
  double cc = 0.0, cd = 0.0;
  std::vector<Eigen::Vector2d> cs(m), ds(m);
  for (std::size_t k = 0; k < m; ++k) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    double theta = 0.0;
    for (std::size_t i = cuts[k] + 1; i <= cuts[k + 1]; ++i) {
      const auto [phi_l, phi_r] = WheelAngles(encoders[i - 1], encoders[i], nominal.counts_per_rev);
      const double dtheta = j21 * phi_l + j22 * phi_r;
      const double mid = theta + dtheta / 2.0;
      c += (j22 * phi_r - j21 * phi_l) / 2.0 * Eigen::Vector2d(std::cos(mid), std::sin(mid));
      theta += dtheta;
    }
    const double h0 = heading[cuts[k]];
    const Eigen::Vector2d dp = reference_position_m[cuts[k + 1]] - reference_position_m[cuts[k]];
    const Eigen::Vector2d d(std::cos(h0) * dp.x() + std::sin(h0) * dp.y(),
                            -std::sin(h0) * dp.x() + std::cos(h0) * dp.y());
    cs[k] = c;
    ds[k] = d;
    cc += c.squaredNorm();
    cd += c.dot(d);
  }
  if (cc <= 0.0) {
    out.message = "odometry calibration refused: no translation in the data";
    return out;
  }
  const double b = cd / cc;
  double rss_t = 0.0;
  for (std::size_t k = 0; k < m; ++k) rss_t += (ds[k] - b * cs[k]).squaredNorm();
  const double var_b = rss_t / static_cast<double>(std::max<std::size_t>(1, 2 * m - 1)) / cc;
  if (!(b > 0.0) || !(-j21 * b > 0.0) || !(j22 * b > 0.0)) {
    out.message = "odometry calibration refused: the fit gives non-positive radii or track (wrong encoder signs?)";
    return out;
  }

  OdometryCalibration cal;
  cal.parameters = nominal;
  cal.parameters.left_radius_m = -j21 * b;
  cal.parameters.right_radius_m = j22 * b;
  cal.parameters.track_m = b;
  // d(r_L, r_R, b) / d(J21, J22, b); J and b treated as independent (Censi et al. keep the
  // cross term, which is small when the intervals are many).
  Eigen::Matrix3d g;
  g << -b, 0.0, -j21, 0.0, b, j22, 0.0, 0.0, 1.0;
  Eigen::Matrix3d cov_in = Eigen::Matrix3d::Zero();
  cov_in.topLeftCorner<2, 2>() = cov_j;
  cov_in(2, 2) = var_b;
  cal.covariance = g * cov_in * g.transpose();
  cal.left_radius_std_m = std::sqrt(cal.covariance(0, 0));
  cal.right_radius_std_m = std::sqrt(cal.covariance(1, 1));
  cal.track_std_m = std::sqrt(cal.covariance(2, 2));
  cal.e_d = cal.parameters.right_radius_m / cal.parameters.left_radius_m;
  cal.e_b = b / nominal.track_m;
  cal.intervals = m;
  cal.total_rotation_rad = rotation;
  cal.condition_number = cond;
  cal.heading_rms_rad = std::sqrt(res_h.squaredNorm() / static_cast<double>(m));
  cal.translation_rms_m = std::sqrt(rss_t / static_cast<double>(m));
  out.calibration = cal;
  return out;
}

// Borenstein & Feng 1996, eqs. for the centres of gravity of the return-position errors:
// alpha = (x_cg,cw + x_cg,ccw) / (-4 L), beta = (x_cg,cw - x_cg,ccw) / (-4 L),
// R = (L / 2) / sin(beta / 2), E_d = (R + b/2) / (R - b/2), E_b = (pi/2) / (pi/2 - alpha).
std::optional<UmbmarkResult> Umbmark(const std::vector<UmbmarkRun>& cw, const std::vector<UmbmarkRun>& ccw,
                                     double side_m, double track_m) {
  if (cw.empty() || ccw.empty() || !(side_m > 0.0) || !(track_m > 0.0)) return std::nullopt;
  UmbmarkResult r;
  for (const auto& run : cw) r.cw_cg_x_m += run.error_x_m, r.cw_cg_y_m += run.error_y_m;
  for (const auto& run : ccw) r.ccw_cg_x_m += run.error_x_m, r.ccw_cg_y_m += run.error_y_m;
  r.cw_cg_x_m /= static_cast<double>(cw.size());
  r.cw_cg_y_m /= static_cast<double>(cw.size());
  r.ccw_cg_x_m /= static_cast<double>(ccw.size());
  r.ccw_cg_y_m /= static_cast<double>(ccw.size());
  r.alpha_rad = (r.cw_cg_x_m + r.ccw_cg_x_m) / (-4.0 * side_m);
  r.beta_rad = (r.cw_cg_x_m - r.ccw_cg_x_m) / (-4.0 * side_m);
  if (std::abs(r.beta_rad) < 1e-12) {
    r.e_d = 1.0;
  } else {
    const double radius = (side_m / 2.0) / std::sin(r.beta_rad / 2.0);
    r.e_d = (radius + track_m / 2.0) / (radius - track_m / 2.0);
  }
  r.e_b = (std::numbers::pi / 2.0) / (std::numbers::pi / 2.0 - r.alpha_rad);
  r.e_max_syst_m = std::max(std::hypot(r.cw_cg_x_m, r.cw_cg_y_m), std::hypot(r.ccw_cg_x_m, r.ccw_cg_y_m));
  return r;
}

}  // namespace navcal::core
