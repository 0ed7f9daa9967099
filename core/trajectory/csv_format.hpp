#pragma once

#include <string>

#include "core/trajectory/pose_track.hpp"

namespace navcal::core {

/// Parses navcal's CSV trajectory: `t_s,x_mm,y_mm`, optional `z_mm`, optional `theta_rad` (yaw).
/// An empty `theta_rad` on every row means "no heading"; some rows empty and others not is an
/// InputError naming the line.
PoseTrack ParseCsvTrajectory(const std::string& text, const std::string& source);
/// `t_s,x_mm,y_mm[,z_mm],theta_rad` with `theta_rad` empty when the track has no orientation;
/// `z_mm` only when some z is not 0. Only the yaw of a 3-D orientation survives.
std::string FormatCsvTrajectory(const PoseTrack& track);

}  // namespace navcal::core
