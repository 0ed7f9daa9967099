#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/trajectory/pose_track.hpp"

namespace navcal::core {

/// KITTI's frame period when no times file is given: frame k is at k x 0.1 s (10 Hz), seconds.
inline constexpr double kKittiFramePeriodS = 0.1;

/// Parses KITTI poses: 12 numbers a line, the 3 x 4 matrix [R | t] row by row (world_from_camera,
/// metres; the camera frame has its ground plane in x-z). `times_s` (one per pose line, as
/// KITTI's times.txt) gives the times; without it frame k is at k x kKittiFramePeriodS and the
/// track's note says so. A rotation that is not orthonormal to 1e-4 is refused with its line.
PoseTrack ParseKitti(const std::string& text, const std::string& source,
                     const std::optional<std::vector<double>>& times_s = std::nullopt);
/// Parses a KITTI times.txt: one time in seconds a line.
std::vector<double> ParseKittiTimes(const std::string& text, const std::string& source);
/// KITTI text (12 numbers a line, %.9e); times are not part of the format.
std::string FormatKitti(const PoseTrack& track);

}  // namespace navcal::core
