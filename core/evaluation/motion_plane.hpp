#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace navcal::core {

/// The plane a trajectory moves in, fitted by principal components.
struct MotionPlane {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();  ///< centroid of the points, metres
  /// Columns: the plane's x and y axes and its unit normal, in the points' frame. The smallest
  /// rotation that takes the frame's z axis to the normal, so that points already in the x-y
  /// plane keep their x and y.
  Eigen::Matrix3d world_from_plane = Eigen::Matrix3d::Identity();
  double out_of_plane_rms_m = 0.0;  ///< RMS distance of the points from the plane, metres
  double in_plane_extent_m = 0.0;   ///< RMS distance from the centroid within the plane, metres
  Eigen::Vector3d normal() const { return world_from_plane.col(2); }
  /// A point in plane coordinates (x, y in the plane, z along the normal).
  Eigen::Vector3d ToPlane(const Eigen::Vector3d& point_m) const {
    return world_from_plane.transpose() * (point_m - origin_m);
  }
};

/// Fits the plane of `points`: the normal is the direction of least variance, turned to point
/// along +z (for a normal within 1e-3 of horizontal: along -y, up in KITTI's camera frame). For
/// points on a line the plane through the line that is closest to horizontal (up: +z, or -y for a
/// line along z). nullopt with `why` for fewer than 3 points or all points equal.
std::optional<MotionPlane> FitMotionPlane(const std::vector<Eigen::Vector3d>& points, std::string* why = nullptr);

}  // namespace navcal::core
