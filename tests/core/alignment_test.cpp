#include "core/evaluation/alignment.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace navcal::core {
namespace {

TEST(Alignment, KabschRecoversARigidMotionAndNeverAReflection) {
  const Pose2 truth{1.2, -0.7, 2.9};
  std::vector<Eigen::Vector2d> a, b;
  for (int i = 0; i < 20; ++i) {
    const Pose2 p{0.1 * i, 0.03 * i * i - 0.2, 0.0};
    a.emplace_back(p.x_m, p.y_m);
    const Pose2 q = truth * p;
    b.emplace_back(q.x_m, q.y_m);
  }
  double rms = 1.0;
  const auto fit = FitRigid2D(a, b, 1e-6, &rms);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->x_m, truth.x_m, 1e-12);
  EXPECT_NEAR(fit->y_m, truth.y_m, 1e-12);
  EXPECT_NEAR(WrapAngle(fit->theta_rad - truth.theta_rad), 0.0, 1e-12);
  EXPECT_LT(rms, 1e-12);
  // Mirrored points: the best proper rotation, not the reflection (S = diag(1, det U det V)).
  std::vector<Eigen::Vector2d> mirrored;
  for (const auto& p : b) mirrored.emplace_back(p.x(), -p.y());
  const auto m = FitRigid2D(a, mirrored, 1e-6, &rms);
  ASSERT_TRUE(m);
  EXPECT_GT(rms, 0.01);  // a rotation cannot fit a mirror image
  // Collinear points still define the rotation; coincident ones do not.
  EXPECT_TRUE(FitRigid2D({{0, 0}, {1, 0}}, {{0, 0}, {0, 1}}));
  EXPECT_FALSE(FitRigid2D({{0, 0}, {0, 0}}, {{0, 0}, {0, 1}}, 0.01));
}

TEST(Alignment, MethodsOnADriftingOdometry) {
  // Odometry frame rotated 0.4 rad and shifted; odometry heading error grows linearly, so the
  // position error grows with distance. The initial fit must recover the frame from the first
  // metres; the whole-path fit spreads the drift and reports a smaller RMS (why it is diagnostic).
  const Pose2 floor_from_odom{0.5, 0.3, 0.4};
  std::vector<double> t, heading;
  std::vector<Pose2> odom;
  std::vector<Eigen::Vector2d> ref;
  for (int i = 0; i <= 1000; ++i) {
    const double ti = i * 0.02, s = 0.3 * ti;  // 0.3 m/s straight along the odometry x axis
    const Pose2 true_in_odom{s, 0.0, 0.0};
    const Pose2 f = floor_from_odom * true_in_odom;
    t.push_back(ti);
    ref.emplace_back(f.x_m, f.y_m);
    heading.push_back(f.theta_rad);
    // Heading error 0.2 deg per metre: the odometry curves slowly away.
    const double err = 0.2 * M_PI / 180.0 * s;
    odom.push_back({s * std::cos(err / 2), s * std::sin(err / 2), err});
  }
  AlignmentConfig cfg;
  cfg.initial_s = 2.0;
  cfg.initial_m = 0.3;
  const auto initial = AlignOdometry(t, odom, ref, heading, cfg);
  ASSERT_TRUE(initial);
  EXPECT_EQ(initial->points, 101u);  // 2 s at 50 Hz (0.6 m > 0.3 m)
  // Over the first 0.6 m the odometry's own heading error reaches 2.1 mrad, its chord direction
  // half that: the fitted frame must be within the 2.1 mrad the data itself carries.
  EXPECT_NEAR(initial->floor_from_odom.theta_rad, floor_from_odom.theta_rad, 2.1e-3);
  EXPECT_GT(std::abs(initial->floor_from_odom.theta_rad - floor_from_odom.theta_rad), 1e-4);  // but not exact
  cfg.method = AlignmentMethod::kKnownStart;
  const auto known = AlignOdometry(t, odom, ref, heading, cfg);
  ASSERT_TRUE(known);
  EXPECT_NEAR(known->floor_from_odom.theta_rad, 0.4, 1e-12);
  EXPECT_NEAR(known->floor_from_odom.x_m, 0.5, 1e-12);
  cfg.method = AlignmentMethod::kWholePath;
  const auto whole = AlignOdometry(t, odom, ref, heading, cfg);
  ASSERT_TRUE(whole);
  EXPECT_EQ(whole->points, t.size());
  EXPECT_GT(std::abs(whole->floor_from_odom.theta_rad - 0.4), 0.005);  // rotated to hide the drift
  std::string why;
  EXPECT_FALSE(AlignOdometry(t, odom, ref, {}, {AlignmentMethod::kKnownStart}, &why));
  EXPECT_NE(why.find("heading"), std::string::npos);
}

TEST(Alignment, ATrackShorterThanTheInitialSegmentSaysSo) {
  // 1.5 s of a robot driving at 0.3 m/s (a recording cut short): 45 cm would pass the extent
  // check, but the initial segment needs 3 s, so the alignment is refused with the reason.
  std::vector<double> t;
  std::vector<Pose2> odom;
  std::vector<Eigen::Vector2d> ref;
  for (int i = 0; i <= 75; ++i) {
    t.push_back(100.0 + 0.02 * i);
    odom.push_back({0.006 * i, 0.0, 0.0});
    ref.emplace_back(0.5 + 0.006 * i, 0.5);
  }
  std::string why;
  EXPECT_FALSE(AlignOdometry(t, odom, ref, {}, AlignmentConfig{}, &why));
  EXPECT_EQ(why, "too short to align: 1.5 s of track, needs 3.0");
  AlignmentConfig known_start;
  known_start.method = AlignmentMethod::kWholePath;
  EXPECT_TRUE(AlignOdometry(t, odom, ref, {}, known_start));  // other methods have no minimum time
}

}  // namespace
}  // namespace navcal::core
