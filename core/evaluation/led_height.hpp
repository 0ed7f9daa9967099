#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/floor_calibration.hpp"
#include "core/evaluation/trajectory.hpp"

namespace navcal::core {

/// Where the ray through the floor-model point `mapped_m` (at calibration height) meets height
/// `led_height_m`: p_h = C_xy + (p_c - C_xy) (C_z - h) / (C_z - h_c), C the camera's centre of
/// projection in floor coordinates (metres, z up from the floor). Heights in metres above the floor.
Eigen::Vector2d CorrectLedHeight(const Eigen::Vector2d& mapped_m, double led_height_m, double calibration_height_m,
                                 const Eigen::Vector3d& camera_centre_m);

/// A camera track of an LED at `led_height_m` mapped at `calibration_height_m`, every position
/// corrected as above. Headings are kept: the correction scales about the nadir, which keeps
/// directions (both LEDs of a pair at one height).
Trajectory CorrectLedHeight(const Trajectory& track, double led_height_m, double calibration_height_m,
                            const Eigen::Vector3d& camera_centre_m);

/// The camera centre found from two calibrations, with its quality figures.
struct CameraCentreEstimate {
  Eigen::Vector3d centre_m;  ///< floor coordinates, z up from the floor, metres
  double rms_miss_m = 0.0;   ///< RMS distance of the rays from the centre, metres
  std::size_t rays = 0;      ///< rays used
};

/// The camera centre from two calibrations of the same camera at two heights (each a FloorModel
/// with its height): the ray through pixel p is the line through (Map_1(p), h1) and (Map_2(p), h2);
/// the centre is the point closest to all rays in the least-squares sense. nullopt (with why) when
/// the heights are equal, fewer than 2 pixels are given or the rays are parallel.
std::optional<CameraCentreEstimate> EstimateCameraCentre(const FloorModel& at_h1, double h1_m, const FloorModel& at_h2,
                                                         double h2_m, const std::vector<Eigen::Vector2d>& pixels,
                                                         std::string* why = nullptr);

}  // namespace navcal::core
