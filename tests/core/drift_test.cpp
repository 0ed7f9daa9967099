#include "core/evaluation/drift.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace navcal::core {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// A 12 m drive along x at 0.3 m/s, 50 Hz; the estimate is displaced sideways by k s.
struct Synthetic {
  std::vector<double> t;
  std::vector<Pose2> ref, est;
};
Synthetic LinearDrift(double k, double heading_k_rad_per_m) {
  Synthetic d;
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * 0.02, s = 0.3 * t;
    d.t.push_back(t);
    d.ref.push_back({s, 1.0, 0.0});
    d.est.push_back({s, 1.0 + k * s, heading_k_rad_per_m * s});
  }
  return d;
}

TEST(Drift, LinearErrorGrowthIsRecovered) {
  const double k = 2.5e-3;  // the paper's 2.5 mm/m
  const auto d = LinearDrift(k, 0.0);
  const auto r = EvaluateDrift(d.t, d.ref, d.est, false);
  ASSERT_TRUE(r.rate);
  EXPECT_NEAR(*r.rate, k, 1e-12);  // exact data: rounding only
  ASSERT_TRUE(r.rate_ci_lo && r.rate_ci_hi);
  EXPECT_NEAR(*r.rate_ci_lo, k, 1e-12);  // no noise, no spread
  EXPECT_NEAR(*r.rate_ci_hi, k, 1e-12);
  EXPECT_NEAR(r.distance_m, 12.0, 1e-9);
  EXPECT_NEAR(r.max_error_m, 0.030, 1e-12);
  EXPECT_NEAR(r.final_error_m, 0.030, 1e-12);
  // Re-anchoring: 10 mm after 4 m, 20 mm after 8 m, 50 mm never (30 mm at the end).
  ASSERT_EQ(r.reanchor.size(), 3u);
  ASSERT_TRUE(r.reanchor[0].distance_m);
  EXPECT_NEAR(*r.reanchor[0].distance_m, 4.0, 0.006 + 1e-9);  // one 6 mm sample step
  EXPECT_NEAR(*r.reanchor[0].time_s, 4.0 / 0.3, 0.02 + 1e-9);
  EXPECT_NEAR(*r.reanchor[1].distance_m, 8.0, 0.006 + 1e-9);
  EXPECT_FALSE(r.reanchor[2].distance_m);
  EXPECT_NEAR(*r.reanchor[2].predicted_distance_m, 20.0, 1e-6);
  // Segments without a heading: the estimate is the reference line turned by atan k, a constant
  // heading offset that KITTI segments (taken in each segment's start frame) do not count; what
  // remains is its stretch sqrt(1 + k^2) - 1 = 0.0003 %.
  for (const auto& seg : r.segments) {
    if (seg.length_m <= 10.0) {
      ASSERT_GT(seg.count, 0u) << seg.length_m;
      EXPECT_NEAR(seg.translation_pct, 0.0, 1e-3) << seg.length_m;
    }
  }
  // With headings (both 0) the estimate moves sideways of its own heading: k L over L, 0.25 %.
  const auto h = EvaluateDrift(d.t, d.ref, d.est, true);
  for (const auto& seg : h.segments) {
    if (seg.length_m <= 10.0) EXPECT_NEAR(seg.translation_pct, 0.25, 0.25 * 0.01) << seg.length_m;  // 6 mm steps
  }
}

TEST(Drift, SegmentsWithoutHeadingMatchKittiOnACurvingEstimate) {
  // The estimate curves away (its heading error grows by 0.3 deg/m, its positions follow it)
  // after it has already turned by 2 degrees: the floor-frame displacements would charge every
  // segment with those 2 degrees (3.5%); the segment's own start frame charges only kappa L / 2.
  const double kappa = 0.3 * kDeg, offset = 2.0 * kDeg;
  Synthetic d;
  double ex = 0.0, ey = 1.0;
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * 0.02, s = 0.3 * t;
    if (i > 0) {
      const double mid = offset + kappa * (s - 0.003);
      ex += 0.006 * std::cos(mid), ey += 0.006 * std::sin(mid);
    }
    d.t.push_back(t);
    d.ref.push_back({s, 1.0, 0.0});
    d.est.push_back({ex, ey, offset + kappa * s});
  }
  const auto with = EvaluateDrift(d.t, d.ref, d.est, true);
  const auto without = EvaluateDrift(d.t, d.ref, d.est, false);
  ASSERT_EQ(with.segments.size(), without.segments.size());
  for (std::size_t k = 0; k < with.segments.size(); ++k) {
    if (with.segments[k].count == 0) continue;
    const double expected = 100.0 * kappa * with.segments[k].length_m / 2.0;
    EXPECT_NEAR(with.segments[k].translation_pct, expected, 0.02 * expected) << with.segments[k].length_m;
    // The fitted start rotation of a centred window on an arc is the tangent at its centre
    // (up to the path's ends, where the window is one-sided): within 2% of the exact figure.
    EXPECT_NEAR(without.segments[k].translation_pct, with.segments[k].translation_pct,
                0.02 * with.segments[k].translation_pct)
        << with.segments[k].length_m;
  }
}

TEST(Drift, HeadingDriftInDegreesPerMetre) {
  const double hk = 0.3 * kDeg;  // 0.3 deg/m
  const auto d = LinearDrift(0.0, hk);
  const auto r = EvaluateDrift(d.t, d.ref, d.est, true);
  ASSERT_TRUE(r.heading_rate_rad_per_m);
  EXPECT_NEAR(*r.heading_rate_rad_per_m / kDeg, 0.3, 1e-9);
  EXPECT_NEAR(r.final_heading_error_rad, 12 * hk, 1e-12);
  // KITTI rotation error of a linearly growing heading error is the same 0.3 deg/m.
  for (const auto& seg : r.segments) EXPECT_NEAR(seg.rotation_deg_per_m, 0.3, 0.3 * 0.01) << seg.length_m;
}

TEST(Drift, ShortPathGivesNoRate) {
  const auto d = LinearDrift(1e-3, 0.0);
  const std::vector<double> t(d.t.begin(), d.t.begin() + 50);  // 0.3 m
  const std::vector<Pose2> a(d.ref.begin(), d.ref.begin() + 50), b(d.est.begin(), d.est.begin() + 50);
  const auto r = EvaluateDrift(t, a, b, false);
  EXPECT_FALSE(r.rate);
  EXPECT_FALSE(r.rate_note.empty());
  EXPECT_EQ(r.segments[0].count, 0u);  // 0.5 m segments do not fit in 0.3 m
}

TEST(Drift, BlockBootstrapIntervalCoversTheTruth) {
  // 100 seeded repetitions of 20 m at 100 samples/m, e = k s + AR(1) noise (phi 0.8, 3 mm):
  // the 95% interval must cover k in at least 90 of them (the task's requirement). Measured over
  // 400 repetitions the block percentile interval covers about 92% here (blocks of 100 samples
  // lose a little of the correlation at their joins), 94% for white noise.
  const double k = 2.0e-3;
  int covered = 0;
  double width_sum = 0.0;
  for (int rep = 0; rep < 100; ++rep) {
    std::mt19937_64 rng(1000 + rep);
    std::vector<double> s, e;
    double noise = 0.0;
    for (int i = 0; i < 2000; ++i) {
      // Sum of 12 uniforms - 6: a deterministic, library-independent normal.
      double z = -6.0;
      for (int j = 0; j < 12; ++j) z += static_cast<double>(rng() >> 11) / 9007199254740992.0;
      noise = 0.8 * noise + 0.6 * 3e-3 * z;
      s.push_back(0.01 * i);
      e.push_back(k * s.back() + noise);
    }
    const auto [lo, hi] = BootstrapSlopeInterval(s, e, 400, 20, 77 + rep);
    const double slope = SlopeThroughOrigin(s, e);
    EXPECT_LE(lo, slope);
    EXPECT_GE(hi, slope);
    if (lo <= k && k <= hi) ++covered;
    width_sum += hi - lo;
  }
  EXPECT_GE(covered, 90);
  // And the interval is informative: on average narrower than the 2 mm/m being measured.
  EXPECT_LT(width_sum / 100.0, k);
}

TEST(Drift, BootstrapIsDeterministic) {
  std::vector<double> s, e;
  for (int i = 0; i < 300; ++i) s.push_back(i * 0.01), e.push_back(0.002 * i * 0.01 + 1e-3 * std::sin(i));
  EXPECT_EQ(BootstrapSlopeInterval(s, e, 200, 20, 5), BootstrapSlopeInterval(s, e, 200, 20, 5));
  EXPECT_NE(BootstrapSlopeInterval(s, e, 200, 20, 5), BootstrapSlopeInterval(s, e, 200, 20, 6));
}

}  // namespace
}  // namespace navcal::core

namespace navcal::core {
namespace {

TEST(Drift, PathLengthIgnoresNoiseOnAStandingRobot) {
  // 1500 samples of +-1 mm jitter: plain summation gives ~2 m, the chord length stays below
  // one chord step (10 mm) plus the jitter.
  std::vector<Pose2> still;
  for (int i = 0; i < 1500; ++i) still.push_back({1.0 + ((i % 3) - 1) * 1e-3, 2.0 + ((i % 2) ? 1e-3 : -1e-3), 0.0});
  EXPECT_LT(ChordPathLengths(still, 0.01).back(), 0.012);
}

}  // namespace
}  // namespace navcal::core
