#pragma once

#include <optional>

#include <Eigen/Core>

#include "core/calibration/floor_calibration.hpp"

namespace navcal::core {

/// The pixel that `model` maps to `point_in_floor_m` (Newton iterations on the pixel -> floor
/// model from `guess_px`); nullopt when it does not converge to 0.01 px.
std::optional<Eigen::Vector2d> FloorToPixel(const FloorModel& model, const Eigen::Vector2d& point_in_floor_m,
                                            const Eigen::Vector2d& guess_px);

}  // namespace navcal::core
