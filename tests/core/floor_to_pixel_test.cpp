// core::FloorToPixel inverts a fitted pixel -> floor model: the overlay of `navcal track` draws
// floor positions (the odometry) on the image through it.
#include "core/calibration/floor_to_pixel.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/calibration/floor_calibration.hpp"

namespace navcal::core {
namespace {

// A smooth, clearly nonlinear pixel -> floor map (3.5 mm a pixel, a barrel-like cubic term and
// a shear), sampled on a 9 x 7 grid of pixels: the fitted model has terms of every kind.
Eigen::Vector2d RadialTrueFloor(const Eigen::Vector2d& px) {
  const Eigen::Vector2d c = px - Eigen::Vector2d(320, 240);
  const double r2 = c.squaredNorm() / (320.0 * 320.0);
  return 0.0035 * (c * (1.0 + 0.08 * r2) + Eigen::Vector2d(0.05 * c.y(), 0.0)) + Eigen::Vector2d(1.1, 0.8);
}

std::vector<ReferencePoint> GridPoints() {
  std::vector<ReferencePoint> points;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 7; ++j) {
      const Eigen::Vector2d px(20 + 75.0 * i, 20 + 73.0 * j);
      points.push_back({std::to_string(points.size() + 1), px, RadialTrueFloor(px)});
    }
  return points;
}

FloorModel FittedModel() { return CalibrateFloor(GridPoints(), FloorCalibrationConfig{}).chosen.model; }

TEST(FloorToPixel, InvertsTheFittedModelOverTheImage) {
  const FloorModel model = FittedModel();
  for (double x = 30; x < 620; x += 53) {
    for (double y = 25; y < 460; y += 47) {
      const Eigen::Vector2d pixel(x, y);
      const auto back = FloorToPixel(model, model.Map(pixel), Eigen::Vector2d(320, 240));
      ASSERT_TRUE(back) << x << "," << y;
      // Newton stops once a step is below 0.01 px; quadratic convergence leaves far less.
      EXPECT_LT((*back - pixel).norm(), 0.01) << x << "," << y;
    }
  }
}

TEST(FloorToPixel, AFloorPointNoPixelMapsToHasNoPixel) {
  // An affine model maps every pixel somewhere; a constant one (no pixel moves the point) cannot
  // be inverted: the Jacobian is singular and the answer is "none", not a made-up pixel.
  FloorModel flat = FitPolynomialOrder(GridPoints(), 2).model;
  ASSERT_EQ(flat.kind, FloorModelKind::kPolynomial);
  flat.polynomial.coefficients.setZero();
  EXPECT_FALSE(FloorToPixel(flat, Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(320, 240)));
}

}  // namespace
}  // namespace navcal::core
