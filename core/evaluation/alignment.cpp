#include "core/evaluation/alignment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "core/base/error.hpp"

namespace navcal::core {

void AlignmentConfig::Validate() const {
  const auto check = [](const char* field, double value) {
    if (!(value >= 0.0) || !std::isfinite(value))
      throw InputError(std::string("alignment ") + field + ": " + std::to_string(value) +
                       " is not a finite value >= 0");
  };
  check("initial_s", initial_s);
  check("initial_m", initial_m);
  check("min_extent_m", min_extent_m);
}

const char* AlignmentMethodName(AlignmentMethod method) {
  switch (method) {
    case AlignmentMethod::kKnownStart:
      return "known_start";
    case AlignmentMethod::kInitialSegment:
      return "initial_segment";
    case AlignmentMethod::kWholePath:
      return "whole_path";
    case AlignmentMethod::kNone:
      return "none";
  }
  return "unknown";
}

// Kabsch in 2-D: with centred points, H = sum a_i b_i^T = U S V^T and R = V diag(1, det U det V) U^T
// (the sign term turns a reflection into the nearest rotation); t = mean(b) - R mean(a).
std::optional<Pose2> FitRigid2D(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                                double min_extent_m, double* rms_m) {
  if (a.size() != b.size() || a.size() < 2) return std::nullopt;
  Eigen::Vector2d ma = Eigen::Vector2d::Zero(), mb = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= static_cast<double>(a.size());
  mb /= static_cast<double>(b.size());
  Eigen::Matrix2d h = Eigen::Matrix2d::Zero();
  double extent = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    h += (a[i] - ma) * (b[i] - mb).transpose();
    extent = std::max(extent, (a[i] - ma).norm());
  }
  if (extent < min_extent_m) return std::nullopt;
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix2d u = svd.matrixU(), v = svd.matrixV();
  Eigen::Matrix2d s = Eigen::Matrix2d::Identity();
  s(1, 1) = u.determinant() * v.determinant();
  const Eigen::Matrix2d r = v * s * u.transpose();
  const Eigen::Vector2d t = mb - r * ma;
  if (rms_m) {
    double sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) sum += (r * a[i] + t - b[i]).squaredNorm();
    *rms_m = std::sqrt(sum / static_cast<double>(a.size()));
  }
  return Pose2{t.x(), t.y(), std::atan2(r(1, 0), r(0, 0))};
}

// Umeyama: with centred points and Sigma = sum b_i a_i^T / n = U D V^T, R = U S V^T with
// S = diag(1, 1, det U det V), s = trace(D S) / sigma_a^2 and t = mean(b) - s R mean(a).
std::optional<Similarity3> FitSimilarity3D(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                                           bool with_scale, double min_extent_m) {
  if (a.size() != b.size() || a.size() < 3) return std::nullopt;
  const double n = static_cast<double>(a.size());
  Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= n, mb /= n;
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double var_a = 0.0, extent = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sigma += (b[i] - mb) * (a[i] - ma).transpose();
    var_a += (a[i] - ma).squaredNorm();
    extent = std::max(extent, (a[i] - ma).norm());
  }
  if (extent < min_extent_m) return std::nullopt;
  sigma /= n, var_a /= n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s(1.0, 1.0, svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0 ? -1.0 : 1.0);
  Similarity3 out;
  out.rotation = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  out.scale = with_scale ? svd.singularValues().dot(s) / var_a : 1.0;
  out.translation = mb - out.scale * out.rotation * ma;
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (out(a[i]) - b[i]).squaredNorm();
  out.rms_m = std::sqrt(sum / n);
  return out;
}

std::optional<Alignment> AlignOdometry(const std::vector<double>& t_s, const std::vector<Pose2>& odom,
                                       const std::vector<Eigen::Vector2d>& reference,
                                       const std::vector<double>& reference_heading, const AlignmentConfig& config,
                                       std::string* why) {
  const auto say = [&](const std::string& text) {
    if (why) *why = text;
    return std::nullopt;
  };
  if (t_s.empty() || odom.size() != t_s.size() || reference.size() != t_s.size())
    return say("alignment: no paired samples");
  Alignment out;
  out.method = config.method;
  if (config.method == AlignmentMethod::kNone) return out;
  if (config.method == AlignmentMethod::kKnownStart) {
    if (reference_heading.size() != t_s.size()) return say("alignment: known start needs a reference heading");
    const Pose2 floor_start{reference[0].x(), reference[0].y(), reference_heading[0]};
    out.floor_from_odom = floor_start * odom[0].Inverse();
    out.points = 1;
    return out;
  }
  std::size_t n = t_s.size();
  if (config.method == AlignmentMethod::kInitialSegment && t_s.back() - t_s.front() < config.initial_s) {
    char text[96];
    std::snprintf(text, sizeof text, "too short to align: %.1f s of track, needs %.1f", t_s.back() - t_s.front(),
                  config.initial_s);
    return say(text);
  }
  if (config.method == AlignmentMethod::kInitialSegment) {
    // Distance as the farthest excursion from the start, not the path length: camera noise on a
    // standing robot adds path length but no extent.
    double reach = 0.0;
    n = 1;
    while (n < t_s.size() && (t_s[n - 1] - t_s[0] < config.initial_s || reach < config.initial_m)) {
      reach = std::max(reach, (reference[n] - reference[0]).norm());
      ++n;
    }
  }
  std::vector<Eigen::Vector2d> a(n), b(reference.begin(), reference.begin() + static_cast<long>(n));
  for (std::size_t i = 0; i < n; ++i) a[i] = {odom[i].x_m, odom[i].y_m};
  double rms = 0.0;
  const auto fit = FitRigid2D(a, b, config.min_extent_m, &rms);
  if (!fit)
    return say("alignment: the first " + std::to_string(n) + " samples span less than " +
               std::to_string(config.min_extent_m) + " m: the heading of the odometry frame is unknown");
  out.floor_from_odom = *fit;
  out.points = n;
  out.fit_span_s = t_s[n - 1] - t_s[0];
  out.rms_m = rms;
  return out;
}

}  // namespace navcal::core
