#include "sim/camera/lens.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "sim/camera/camera_model.hpp"

namespace navcal::sim {
namespace {

LensConfig StrongLens() {
  LensConfig c;  // the paper-like defaults, made stronger so every term matters
  c.k1 = -0.3;
  c.k2 = 0.08;
  c.k3 = -0.01;
  c.p1 = 0.002;
  c.p2 = -0.0015;
  c.s1 = 0.002;
  c.s2 = -0.001;
  c.s3 = -0.0015;
  c.s4 = 0.0005;
  c.tau_x_rad = 0.01;
  c.tau_y_rad = -0.008;
  c.skew_px = 0.0;  // cv::projectPoints has no skew
  return c;
}

// The forward model is OpenCV's 14-parameter model: any disagreement means a convention bug
// (half-pixel shift, normalisation by image size, tilt matrix order).
TEST(Lens, AgreesWithOpenCvProjectPoints) {
  const LensConfig c = StrongLens();
  const Lens lens(c);
  const cv::Matx33d k(c.fx_px, 0, c.cx_px, 0, c.fy_px, c.cy_px, 0, 0, 1);
  const std::vector<double> dist = {c.k1, c.k2, c.p1, c.p2, c.k3, 0,           0,
                                    0,    c.s1, c.s2, c.s3, c.s4, c.tau_x_rad, c.tau_y_rad};
  std::vector<cv::Point3d> points;
  for (double x = -0.5; x <= 0.5; x += 0.05)
    for (double y = -0.4; y <= 0.4; y += 0.05) points.emplace_back(x, y, 1.0);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, dist, expected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point2d got = lens.PixelFromNormalized({points[i].x, points[i].y});
    // Both evaluate the same polynomial in double precision: agreement to rounding.
    EXPECT_NEAR(got.x, expected[i].x, 1e-9) << "at " << points[i];
    EXPECT_NEAR(got.y, expected[i].y, 1e-9) << "at " << points[i];
  }
}

// Round trip over the whole 640x480 image on a 2 px grid (from the half-pixel rim), both directions.
TEST(Lens, RoundTripOverWholeImageBelowHundredthPixel) {
  for (const LensConfig& c : {LensConfig{}, StrongLens()}) {
    LensConfig with_skew = c;
    with_skew.skew_px = 0.4;
    for (const LensConfig& config : {c, with_skew}) {
      const Lens lens(config);
      double worst = 0.0;
      for (double v = -0.5; v <= 479.5; v += 2.0)
        for (double u = -0.5; u <= 639.5; u += 2.0) {
          const auto ideal = lens.Undistort({u, v});
          ASSERT_TRUE(ideal.has_value()) << "no inverse at " << u << "," << v;
          const cv::Point2d back = lens.Distort(*ideal);
          worst = std::max(worst, std::hypot(back.x - u, back.y - v));
          const cv::Point2d fwd = lens.Distort({u, v});
          const auto back2 = lens.Undistort(fwd);
          ASSERT_TRUE(back2.has_value());
          worst = std::max(worst, std::hypot(back2->x - u, back2->y - v));
        }
      // The bound is 0.01 px; Newton converges to ~1e-9 px, so a failure is a real bug.
      EXPECT_LT(worst, 0.01);
    }
  }
}

TEST(Lens, ZeroDistortionIsPinhole) {
  LensConfig c;
  c.k1 = c.k2 = c.k3 = c.p1 = c.p2 = c.s1 = c.s2 = c.s3 = c.s4 = c.tau_x_rad = c.tau_y_rad = 0.0;
  const Lens lens(c);
  const cv::Point2d p = lens.PixelFromNormalized({0.1, -0.2});
  EXPECT_NEAR(p.x, c.cx_px + 0.1 * c.fx_px, 1e-12);  // exact arithmetic, only rounding
  EXPECT_NEAR(p.y, c.cy_px - 0.2 * c.fy_px, 1e-12);
}

// The principal point sees the point straight below the camera: (cx, cy) is a pixel centre in
// OpenCV's convention, no half-pixel shift.
TEST(CameraModel, StraightDownGeometry) {
  CameraConfig c = WithoutDistortion(CameraConfig{});
  c.yaw_deg = c.pitch_deg = c.roll_deg = 0.0;
  const CameraModel model(c);
  const auto centre = model.ProjectToImage({1.115, 0.815}, 0.0);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x, 319.5, 1e-9);
  EXPECT_NEAR(centre->y, 239.5, 1e-9);
  // 1 m along floor x at 2.644 m distance is fx / 2.644 px to the right; floor +y is image up.
  const auto right = model.ProjectToImage({1.115 + 0.2, 0.815 + 0.1}, 0.0);
  ASSERT_TRUE(right.has_value());
  EXPECT_NEAR(right->x, 319.5 + 0.2 * 760.0 / 2.644, 1e-9);
  EXPECT_NEAR(right->y, 239.5 - 0.1 * 760.0 / 2.644, 1e-9);
  // A point at the LED height appears further from the centre by H / (H - h).
  const auto raised = model.ProjectToImage({1.115 + 0.2, 0.815}, 0.15);
  ASSERT_TRUE(raised.has_value());
  EXPECT_NEAR(raised->x - 319.5, 0.2 * 760.0 / (2.644 - 0.15), 1e-9);
}

TEST(CameraModel, FloorFromPixelInvertsProjection) {
  const CameraModel model{CameraConfig{}};
  for (double x = 0.1; x < 2.2; x += 0.3)
    for (double y = 0.1; y < 1.6; y += 0.3) {
      const auto px = model.ProjectToImage({x, y}, 0.15);
      ASSERT_TRUE(px.has_value()) << x << "," << y;
      const auto back = model.FloorFromPixel(*px, 0.15);
      ASSERT_TRUE(back.has_value());
      // 1e-9 m: the inverse is Newton to convergence, so only rounding remains.
      EXPECT_NEAR(back->x, x, 1e-9);
      EXPECT_NEAR(back->y, y, 1e-9);
    }
}

TEST(CameraModel, DefaultRigSeesTheWholeField) {
  const CameraModel model{CameraConfig{}};
  for (const cv::Point2d corner :
       {cv::Point2d(0, 0), cv::Point2d(2.23, 0), cv::Point2d(0, 1.63), cv::Point2d(2.23, 1.63)}) {
    EXPECT_TRUE(model.ProjectToImage(corner, 0.0).has_value()) << corner;
  }
  // About 3.5 mm per pixel near the centre (the paper's rig).
  const auto a = model.ProjectToImage({1.0, 0.8}, 0.0), b = model.ProjectToImage({1.1, 0.8}, 0.0);
  ASSERT_TRUE(a && b);
  const double mm_per_px = 100.0 / std::hypot(b->x - a->x, b->y - a->y);
  EXPECT_NEAR(mm_per_px, 3.5, 0.2);  // f = 760 px at 2644 mm gives 3.48 mm/px
}

}  // namespace
}  // namespace navcal::sim
