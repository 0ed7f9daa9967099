#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/floor_calibration.hpp"

namespace navcal::core {

/// Correlated draws of a fitted floor model's error over a set of pixels: one draw is the error a
/// calibration with other tape and centroid noise would have made at those pixels, smooth over
/// the floor, not independent per pixel. Two sources, by the model:
/// - a polynomial (linear in its coefficients): the parameter error drawn from its covariance
///   sigma^2 C (FloorModel::unscaled_covariance) and mapped through the model's parameter
///   Jacobian at each pixel. Exact for a linear least-squares fit.
/// - a radial model with refits (FloorModel::refit_deltas): the error of each stored refit,
///   mapped exactly (no linearisation). At a single pixel first-order draws of the radial
///   model's covariance spread as its refits do, but the drift rate (a slope of an error's length
///   along a path) does not follow them: on `quick.yaml` (seed 3) its calibration share is 0.10
///   mm/m by first-order draws and 0.17 by refits, and 40 fresh calibrations of the seed-1 rig
///   spread it by 0.185 where first-order draws at those fits gave 0.09-0.21 (scaled to a 1 mm
///   sigma) by where they were linearised. A radial model without refits (a file from before
///   they were stored) falls back to first-order draws.
/// - a blend: the weighted sum of its parts' refit errors, refit k of every part being one refit
///   of the whole blend (RefitDeltas on shared noise), so that the parts' errors are as correlated
///   as the parts' fits to one table are. Without refits a blend has no draws.
/// What neither can show (a model too simple for the lens) is not in the draws.
class FloorModelErrorDraws {
 public:
  /// Empty (Valid() false) when the model has neither refits nor a covariance and sigma.
  FloorModelErrorDraws(const FloorModel& model, const std::vector<Eigen::Vector2d>& pixels);
  bool Valid() const { return valid_; }
  /// The number of distinct draws there are (the refits), or 0 when draws are unlimited.
  std::size_t Count() const { return refit_errors_.size(); }
  /// Draw `k`: the floor error at each pixel, metres; the k-th refit's (modulo Count()), or a
  /// fresh first-order draw from `rng` when Count() is 0.
  std::vector<Eigen::Vector2d> Draw(std::size_t k, std::mt19937_64& rng) const;

 private:
  bool valid_ = false;
  Eigen::MatrixXd factor_;  ///< L with L L^T = sigma^2 C (of the full parameter vector)
  std::vector<Eigen::Matrix<double, 2, Eigen::Dynamic>> jacobians_;
  std::vector<std::vector<Eigen::Vector2d>> refit_errors_;  ///< per refit, per pixel
};

/// A parametric bootstrap of models fitted to one reference table: `count` copies of fresh
/// normal noise of `sigma_m` per axis at the pixels, the same copy for every model; each model
/// (polynomial or radial) refitted to its own predictions at the pixels plus the copy, as it was
/// fitted (a polynomial by least squares; a radial model's lens terms by Levenberg-Marquardt from
/// the model, then its correction, if any, by least squares). Returns one matrix per model of
/// parameter changes (FloorModel::ParameterChange), rows aligned: a copy on which a radial refit
/// did not converge is dropped for all. Empty when fewer than two copies remain. Deterministic:
/// the same inputs and seed give the same rows on every platform.
std::vector<Eigen::MatrixXd> RefitDeltas(const std::vector<const FloorModel*>& models, double sigma_m,
                                         const std::vector<Eigen::Vector2d>& pixels, int count = 40,
                                         std::uint64_t seed = 20170602);

}  // namespace navcal::core
