#pragma once

#include <random>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/floor_calibration.hpp"

namespace navcal::core {

/// Correlated draws of a fitted floor model's error over a set of pixels: the parameter error is
/// drawn from its covariance sigma^2 C (FloorModel::unscaled_covariance) and mapped to the floor
/// through the model's parameter Jacobian at each pixel (first order). One draw is the error a
/// calibration with other tape and centroid noise would have made at those pixels: smooth over
/// the floor, not independent per pixel. What a covariance cannot show (a model too simple for
/// the lens) is not in the draws.
class FloorModelErrorDraws {
 public:
  /// Empty (Valid() false) when the model has no covariance or sigma.
  FloorModelErrorDraws(const FloorModel& model, const std::vector<Eigen::Vector2d>& pixels);
  bool Valid() const { return valid_; }
  /// One draw: the floor error at each pixel, metres.
  std::vector<Eigen::Vector2d> Draw(std::mt19937_64& rng) const;

 private:
  bool valid_ = false;
  Eigen::MatrixXd factor_;  ///< L with L L^T = sigma^2 C (of the full parameter vector)
  std::vector<Eigen::Matrix<double, 2, Eigen::Dynamic>> jacobians_;
};

}  // namespace navcal::core
