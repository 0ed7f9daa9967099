#include "core/evaluation/motion_plane.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace navcal::core {

std::optional<MotionPlane> FitMotionPlane(const std::vector<Eigen::Vector3d>& points, std::string* why) {
  const auto say = [&](const std::string& text) {
    if (why) *why = text;
    return std::nullopt;
  };
  if (points.size() < 3) return say("fewer than 3 positions: no plane");
  MotionPlane plane;
  for (const auto& p : points) plane.origin_m += p;
  plane.origin_m /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) cov += (p - plane.origin_m) * (p - plane.origin_m).transpose();
  cov /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);  // ascending
  if (lambda(2) <= 0.0) return say("every position is the same: no plane");
  Eigen::Vector3d normal = eig.eigenvectors().col(0);
  // On a line (second variance below 1e-12 of the first, rounding) the normal is not determined
  // by the data: take the plane through the line that is closest to horizontal, "up" being +z,
  // or -y (KITTI's camera frame) for a line along z.
  if (lambda(1) < 1e-12 * lambda(2)) {
    const Eigen::Vector3d d = eig.eigenvectors().col(2);
    const Eigen::Vector3d up = std::abs(d.z()) > 0.9 ? Eigen::Vector3d(0, -1, 0) : Eigen::Vector3d::UnitZ();
    normal = (up - up.dot(d) * d).normalized();
  }
  constexpr double kHorizontal = 1e-3;
  if (normal.z() < -kHorizontal || (std::abs(normal.z()) <= kHorizontal && normal.y() > 0.0)) normal = -normal;
  plane.world_from_plane = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal).toRotationMatrix();
  double out = 0.0, in = 0.0;
  for (const auto& p : points) {
    const Eigen::Vector3d q = plane.ToPlane(p);
    out += q.z() * q.z();
    in += q.x() * q.x() + q.y() * q.y();
  }
  plane.out_of_plane_rms_m = std::sqrt(out / static_cast<double>(points.size()));
  plane.in_plane_extent_m = std::sqrt(in / static_cast<double>(points.size()));
  return plane;
}

}  // namespace navcal::core
