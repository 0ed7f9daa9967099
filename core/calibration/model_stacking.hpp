#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/calibration/floor_calibration.hpp"

namespace navcal::core {

/// Stacking (Breiman 1996): the weights w >= 0, sum w = 1, that minimise the squared length of the
/// blended leave-one-out residuals sum_m w_m r_m over the points whose `judged` is true (every point
/// when `judged` is empty), r_m model m's leave-one-out residual vectors (all models fitted to the
/// same points). Solved as equality-constrained least squares, the most negative weight dropped
/// until none is negative. One weight per model.
Eigen::VectorXd StackingWeights(const std::vector<const ModelFit*>& models, const std::vector<bool>& judged = {});

/// RMS of the lengths of `fit`'s leave-one-out residuals over the points whose `judged` is true
/// (every point when `judged` is empty); 0 when none is.
double LooRms(const ModelFit& fit, const std::vector<bool>& judged = {});

/// A blend is judged by the leave-one-out residuals of the points inside the hull of the others
/// when at least this many are (else by every point's): the relative standard error of an RMS
/// from n points is about 1 / sqrt(2 n), 22 % at 10, and fewer would weigh models by noise. The
/// paper's 6 x 3 grid has 4 such points, each real-lens view 14 of its 27 fit corners.
inline constexpr int kMinInteriorPoints = 10;

/// Only models whose leave-one-out RMS is within this factor of the best are blended. Weights fitted
/// to a few tens of leave-one-out residuals give a model twice as wrong a share by chance more than
/// by merit: on the paper's 6 x 3 grid (quick and paper scenarios) an affine model with 3 times the
/// best LOO took 6 % of the blend and made its control-point error 1.11 mm instead of 0.92; on the
/// real-lens fixture the factor costs 0.818 -> 0.825 of OpenCV's error (docs/calibration.md).
inline constexpr double kBlendLooFactor = 2.0;

/// Weights below this share are dropped from a blend (and the rest renormalised): they change
/// no prediction by more than a fraction of the noise.
inline constexpr double kMinBlendWeight = 0.01;

/// The blend of `models` (polynomial or radial, fitted to the same points) with `weights`, as a
/// fit: residuals, leave-one-out residuals and leverages are the weighted sums of the parts' (the
/// leave-one-out residuals so only to first order: the weights are not refitted without the point,
/// so the blend's LOO RMS is slightly optimistic), sigma from its residuals with the weighted mean
/// of the parts' effective parameters as their count. Parts under kMinBlendWeight are left out; a
/// blend of one part is returned as that part.
ModelFit BlendFit(const std::vector<const ModelFit*>& models, const Eigen::VectorXd& weights);

}  // namespace navcal::core
