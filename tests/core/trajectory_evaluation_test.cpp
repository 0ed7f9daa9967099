// Trajectory files evaluated against each other: KITTI's segment metric on a case computed by
// hand, invariance under rigid 3-D transforms, the refusal of motion that is not planar, scale
// alignment, and the latency defaults.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "core/evaluation/evaluation.hpp"
#include "core/evaluation/motion_plane.hpp"
#include "core/trajectory/kitti_format.hpp"

namespace navcal::core {
namespace {

/// KITTI text for planar poses (rotation about z by yaw), written here by hand.
std::string KittiText(const std::vector<std::array<double, 3>>& xy_yaw) {
  std::string out;
  char line[256];
  for (const auto& [x, y, yaw] : xy_yaw) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    std::snprintf(line, sizeof line, "%.17g %.17g 0 %.17g %.17g %.17g 0 %.17g 0 0 1 0\n", c, -s, x, s, c, y);
    out += line;
  }
  return out;
}

TEST(KittiSegments, TinyCaseMatchesTheDevkitDefinitionByHand) {
  // Reference: 21 frames 10 m apart along x, no rotation; path lengths 0, 10, ..., 200 m.
  // Estimate: x stretched by 1 % and a yaw growing 0.001 rad a frame.
  std::vector<std::array<double, 3>> ref, est;
  for (int k = 0; k <= 20; ++k) {
    ref.push_back({10.0 * k, 0.0, 0.0});
    est.push_back({10.1 * k, 0.0, 0.001 * k});
  }
  EvaluationConfig config;
  config.drift.segment_definition = SegmentDefinition::kKitti;
  const auto r =
      EvaluateTrajectories(ParseKitti(KittiText(ref), "gt.txt"), ParseKitti(KittiText(est), "est.txt"), config);
  // Starts every 10 frames: 0, 10, 20. For 100 m the devkit wants the first frame whose path
  // length is *more* than 100 m past the start: from frame 0 that is frame 11 (110 m), from
  // frame 10 none (frame 20 is exactly 200 m). 200 m and more: none. So one segment, 0 -> 11:
  // dGT = (I, 110 x), dEst = (Rz(0.011), 111.1 x), E = dEst^-1 dGT = (Rz(-0.011), Rz(-0.011)(-1.1 x)):
  // translation 1.1 m / 100 m = 1.1 %, rotation 0.011 rad / 100 m.
  ASSERT_EQ(r.drift.segments.size(), 8u);
  EXPECT_DOUBLE_EQ(r.drift.segments[0].length_m, 100.0);
  EXPECT_EQ(r.drift.segments[0].count, 1u);
  for (std::size_t i = 1; i < 8; ++i) EXPECT_EQ(r.drift.segments[i].count, 0u) << i;
  EXPECT_NEAR(r.drift.segments[0].translation_pct, 1.1, 1e-12);
  // acos near 1 turns the trace's 1e-16 rounding into ~1e-14 rad (d theta = d trace / (2 sin theta)).
  EXPECT_NEAR(r.drift.segments[0].rotation_deg_per_m, 0.011 / 100.0 * 180.0 / std::numbers::pi, 1e-13);
  EXPECT_EQ(r.drift.segments_summary.definition, "kitti");
  EXPECT_EQ(r.drift.segments_summary.count, 1u);
  EXPECT_NEAR(*r.drift.segments_summary.translation_pct, 1.1, 1e-12);
  // Frame-synchronous inputs: latency 0 and the report says why.
  EXPECT_EQ(r.sync.time_offset_s, 0.0);
  EXPECT_NE(r.sync.latency_note.find("share their time stamps"), std::string::npos) << r.sync.latency_note;
}

/// A figure-eight at 10 Hz with heading along the motion; the estimate drifts in heading
/// (0.002 rad/s) and scale (+0.3 %), as odometry does.
void FigureEight(PoseTrack& ref, PoseTrack& est) {
  ref = {}, est = {};
  ref.source = "truth.tum", est.source = "estimate.tum";
  ref.has_orientation = est.has_orientation = true;
  for (int k = 0; k <= 600; ++k) {
    const double t = 0.1 * k;
    const double x = 2.0 * std::sin(0.2 * t), y = std::sin(0.4 * t);
    const double yaw = std::atan2(0.4 * std::cos(0.4 * t), 0.4 * std::cos(0.2 * t));
    ref.poses.push_back(PlanarPose(t, x, y, yaw));
    const double drift = 0.002 * t;
    const double c = std::cos(drift) * 1.003, s = std::sin(drift) * 1.003;
    est.poses.push_back(PlanarPose(t, c * x - s * y, s * x + c * y, yaw + drift));
  }
}

PoseTrack Moved(const PoseTrack& in, const Eigen::Isometry3d& g) {
  PoseTrack out = in;
  const Eigen::Quaterniond q(g.linear());
  for (auto& p : out.poses) p.position_m = g * p.position_m, p.orientation = q * p.orientation;
  return out;
}

TEST(TrajectoryEvaluation3D, RigidTransformsOfTheInputsDoNotChangeTheFigures) {
  PoseTrack ref, est;
  FigureEight(ref, est);
  const auto planar = EvaluateTrajectories(ref, est);
  EXPECT_FALSE(planar.plane.fitted);
  ASSERT_TRUE(planar.drift.rate);

  Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
  g.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  g.translation() = Eigen::Vector3d(5, -3, 2);
  ASSERT_GT((g.linear() * Eigen::Vector3d::UnitZ()).z(), 0.0);  // the fitted normal keeps its side
  Eigen::Isometry3d h = Eigen::Isometry3d::Identity();          // the estimate in a frame of its own
  h.linear() = Eigen::AngleAxisd(-1.2, Eigen::Vector3d(0.3, -1, 0.2).normalized()).toRotationMatrix();
  h.translation() = Eigen::Vector3d(-40, 7, 0.5);
  for (const auto& [name, moved_est] : {std::pair{"same transform", Moved(est, g)}, {"own frame", Moved(est, h)}}) {
    SCOPED_TRACE(name);
    const auto moved = EvaluateTrajectories(Moved(ref, g), moved_est);
    EXPECT_TRUE(moved.plane.fitted);
    EXPECT_NEAR((moved.plane.normal - g.linear() * Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-9);
    EXPECT_LT(moved.plane.out_of_plane_rms_m, 1e-12);
    // Rounding of the 3-D rotations only: errors of centimetres agree to 1e-9 m.
    constexpr double kRoundingM = 1e-9;
    EXPECT_NEAR(moved.drift.rms_error_m, planar.drift.rms_error_m, kRoundingM);
    EXPECT_NEAR(moved.drift.final_error_m, planar.drift.final_error_m, kRoundingM);
    EXPECT_NEAR(moved.drift.max_error_m, planar.drift.max_error_m, kRoundingM);
    EXPECT_NEAR(*moved.drift.rate, *planar.drift.rate, 1e-9);
    EXPECT_NEAR(*moved.drift.heading_rate_rad_per_m, *planar.drift.heading_rate_rad_per_m, 1e-9);
    ASSERT_EQ(moved.drift.segments.size(), planar.drift.segments.size());
    for (std::size_t i = 0; i < planar.drift.segments.size(); ++i)
      EXPECT_NEAR(moved.drift.segments[i].translation_pct, planar.drift.segments[i].translation_pct, 1e-7) << i;
  }
}

TEST(TrajectoryEvaluation3D, MotionThatIsNotPlanarIsRefusedUnlessAllowed) {
  PoseTrack helix;
  helix.source = "helix.tum";
  helix.has_orientation = true;
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.1 * k;
    TimedPose3 p = PlanarPose(t, std::cos(0.5 * t), std::sin(0.5 * t), 0.5 * t + std::numbers::pi / 2);
    p.position_m.z() = 0.02 * t;  // 0.6 m of climb on a 1 m circle: 17 % out of plane
    helix.poses.push_back(p);
  }
  try {
    EvaluateTrajectories(helix, helix);
    FAIL() << "a helix was evaluated as planar";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("helix.tum: the motion is not planar", 0), 0u) << what;
    EXPECT_NE(what.find("--allow-3d"), std::string::npos) << what;
  }
  EvaluationConfig allow;
  allow.allow_3d = true;
  const auto r = EvaluateTrajectories(helix, helix, allow);
  EXPECT_NE(r.plane.note.find("--allow-3d"), std::string::npos) << r.plane.note;
  EXPECT_GT(r.plane.out_of_plane_rms_m, 0.1);
  EXPECT_LT(r.drift.rms_error_m, 1e-9);  // the same track against itself
}

TEST(TrajectoryEvaluation3D, ScaleAlignmentRecoversAMonocularScale) {
  PoseTrack ref, est;
  FigureEight(ref, est);
  PoseTrack mono = Moved(ref, Eigen::Isometry3d(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX())));
  for (auto& p : mono.poses) p.position_m *= 0.5;  // a monocular estimate at half scale
  EvaluationConfig config;
  config.alignment.with_scale = true;
  const auto r = EvaluateTrajectories(ref, mono, config);
  ASSERT_TRUE(r.plane.scale);
  EXPECT_NEAR(*r.plane.scale, 2.0, 1e-12);
  EXPECT_LT(r.drift.rms_error_m, 1e-9);
}

TEST(TrajectoryEvaluation3D, AnAutomaticLatencyIsAppliedWithItsUncertainty) {
  PoseTrack ref, est;
  FigureEight(ref, est);
  // The estimate at its own instants (25 Hz, not the reference's), 50 ms late.
  PoseTrack late;
  late.source = "late.tum";
  late.has_orientation = true;
  for (int k = 0; k < 1400; ++k) {
    const double t = 1.0 + 0.04 * k + 0.013;
    late.poses.push_back(*InterpolatePose(ref, t));
    late.poses.back().t_s = t + 0.05;
  }
  const auto r = EvaluateTrajectories(ref, late);
  ASSERT_TRUE(r.sync.latency);
  ASSERT_TRUE(r.sync.latency_std_s);
  EXPECT_TRUE(r.sync.latency_applied);
  // One 10 ms grid step refined by a parabola: a few milliseconds.
  EXPECT_NEAR(r.sync.time_offset_s, -0.05, 0.005);
  EXPECT_LT(*r.sync.latency_std_s, 0.005);
}

TEST(MotionPlane, AStraightKittiDriveLiesInTheGroundPlane) {
  // KITTI's camera frame: forward is z, down is y. A straight drive is a line along z; its plane
  // is the one closest to horizontal, normal -y (up).
  std::vector<Eigen::Vector3d> line;
  for (int k = 0; k < 10; ++k) line.emplace_back(0.0, 1.65, 1.0 * k);
  const auto plane = FitMotionPlane(line);
  ASSERT_TRUE(plane);
  EXPECT_NEAR((plane->normal() - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(plane->out_of_plane_rms_m, 0.0, 1e-12);
}

TEST(EvaluationConfig, ValidateNamesTheFieldAndItsValue) {
  const auto message = [](const EvaluationConfig& c) {
    try {
      c.Validate();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("valid");
  };
  EXPECT_EQ(message({}), "valid");
  EvaluationConfig c;
  c.drift.segment_lengths_m = {1.0, -2.0};
  EXPECT_NE(message(c).find("segment_lengths_m[1]: -2"), std::string::npos) << message(c);
  c = {};
  c.alignment.initial_s = std::nan("");
  EXPECT_NE(message(c).find("initial_s: nan"), std::string::npos) << message(c);
  c = {};
  c.odometry_calibration.interval_s = 0.0;
  EXPECT_NE(message(c).find("interval_s: 0"), std::string::npos) << message(c);
  c = {};
  c.latency.grid_period_s = -0.01;
  EXPECT_NE(message(c).find("latency.grid_period_s: -0.01"), std::string::npos) << message(c);
  c = {};
  c.max_gap_s = -1.0;
  EXPECT_THROW(EvaluateTrajectories(Trajectory({{0, 0, 0, 0}, {1, 1, 0, 0}}, false),
                                    Trajectory({{0, 0, 0, 0}, {1, 1, 0, 0}}, false), c),
               InputError);
}

}  // namespace
}  // namespace navcal::core
