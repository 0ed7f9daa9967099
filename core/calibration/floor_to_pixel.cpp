#include "core/calibration/floor_to_pixel.hpp"

#include <cmath>

#include <Eigen/LU>

namespace navcal::core {

// Newton on f(p) = Map(p) - target with a central-difference Jacobian: the pixel -> floor model
// is smooth and nearly affine over a few pixels, so a handful of steps reach 0.01 px.
std::optional<Eigen::Vector2d> FloorToPixel(const FloorModel& model, const Eigen::Vector2d& point_in_floor_m,
                                            const Eigen::Vector2d& guess_px) {
  constexpr double kStepPx = 0.5;
  Eigen::Vector2d p = guess_px;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const Eigen::Vector2d f = model.Map(p) - point_in_floor_m;
    Eigen::Matrix2d j;
    j.col(0) =
        (model.Map(p + Eigen::Vector2d(kStepPx, 0)) - model.Map(p - Eigen::Vector2d(kStepPx, 0))) / (2 * kStepPx);
    j.col(1) =
        (model.Map(p + Eigen::Vector2d(0, kStepPx)) - model.Map(p - Eigen::Vector2d(0, kStepPx))) / (2 * kStepPx);
    if (!(std::abs(j.determinant()) > 0.0)) return std::nullopt;
    Eigen::Vector2d step = j.inverse() * f;
    // Damped far from the solution: a polynomial fitted to the floor may bend outside its hull.
    const double max_step_px = 200.0;
    if (step.norm() > max_step_px) step *= max_step_px / step.norm();
    p -= step;
    if (!p.allFinite()) return std::nullopt;
    if (step.norm() < 0.01) return p;
  }
  return std::nullopt;
}

}  // namespace navcal::core
