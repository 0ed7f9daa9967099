#include "core/evaluation/clock_sync.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace navcal::core {
namespace {

double Uniform(std::mt19937_64& rng) { return (static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0; }

TEST(ClockSync, LowerHullRecoversOffsetAndSkewTo1ms) {
  // Robot clock 1234.5 s since boot at the host's 1.7e9 s; the robot crystal runs 80 ppm slow;
  // the radio adds 4 ms plus an exponential delay of mean 6 ms (one-sided).
  const double offset = 1.7e9 - 1234.5, skew = 80e-6, base_delay = 0.004;
  std::mt19937_64 rng(7);
  std::vector<ClockPair> pairs;
  for (int i = 0; i < 6000; ++i) {
    const double robot = 1234.5 + i * 0.02;
    const double delay = base_delay - 0.006 * std::log(Uniform(rng));
    pairs.push_back({robot, offset + (1.0 + skew) * robot + delay});
  }
  const auto fit = FitClockLowerHull(pairs);
  ASSERT_TRUE(fit);
  // The task's requirement: the host time of any robot stamp to 1 ms (the line sits on the
  // minimum delay, so it includes the 4 ms radio floor: latency estimation removes that part).
  for (const double robot : {1234.5, 1294.5, 1354.5})
    EXPECT_NEAR(fit->HostTime(robot), offset + (1.0 + skew) * robot + base_delay, 1e-3) << robot;
  // 120 s with delays reaching the floor within ~0.1 ms at both ends: skew to a few ppm.
  EXPECT_NEAR(fit->skew, skew, 3e-6);
  EXPECT_NEAR(fit->median_delay_s, 0.006 * std::log(2.0), 1.5e-3);
  EXPECT_EQ(fit->pairs, pairs.size());
}

TEST(ClockSync, LowerHullRefusesDegenerateInput) {
  std::string why;
  EXPECT_FALSE(FitClockLowerHull({{1.0, 5.0}}, &why));
  EXPECT_NE(why.find("at least 2"), std::string::npos);
  EXPECT_FALSE(FitClockLowerHull({{1.0, 5.0}, {1.0, 6.0}}, &why));
}

/// A band-limited "angular rate": a few sinusoids like a robot turning back and forth.
double Rate(double t) {
  return 0.8 * std::sin(0.9 * t) + 0.5 * std::sin(2.3 * t + 1.0) + 0.3 * std::sin(4.1 * t + 2.0);
}

void CheckLag(double true_lag) {
  // Camera at 25 Hz, gyro at 50 Hz with its stamps late by true_lag, both noisy.
  std::mt19937_64 rng(11);
  std::vector<double> ta, a, tb, b;
  for (int i = 0; i < 25 * 60; ++i) {
    ta.push_back(i * 0.04);
    a.push_back(Rate(i * 0.04) + 0.02 * (Uniform(rng) - 0.5));
  }
  for (int i = 0; i < 50 * 60; ++i) {
    const double t = 0.013 + i * 0.02;
    tb.push_back(t);
    b.push_back(Rate(t - true_lag) + 0.02 * (Uniform(rng) - 0.5));
  }
  std::string why;
  const auto est = EstimateLag(ta, a, tb, b, {}, &why);
  ASSERT_TRUE(est) << why;
  // Required: 1 ms. The parabola on a 10 ms grid of a smooth peak is good to a fraction of that.
  EXPECT_NEAR(est->lag_s, true_lag, 1e-3);
  EXPECT_GT(est->peak_correlation, 0.95);
}

/// A drive's speed, m/s: stops and cruises joined by ramps of 0.1 s (starts and stops as sharp
/// as a robot's): 4 s a cycle.
double Speed(double t) {
  const double u = std::fmod(t, 4.0);
  if (u < 0.5) return 0.0;
  if (u < 0.6) return 0.35 * (u - 0.5) / 0.1;
  if (u < 3.4) return 0.35;
  if (u < 3.5) return 0.35 * (3.5 - u) / 0.1;
  return 0.0;
}

// The peak refined on fine lags (clock_sync.cpp) is found to a fifth of a millisecond in a speed
// profile of stops and cruises, with or without 30 % of b's samples lost (on quick.yaml the grid
// parabola moved by +0.4 ms on average when 30 % of the telemetry was lost; these idealised ramps
// give a peak round enough that it did not, so this checks the refinement, not that failure).
TEST(ClockSync, StopAndGoSpeedGivesTheLagToAFifthOfAMillisecondWithOrWithoutLoss) {
  for (const double true_lag : {0.0179, 0.0151, -0.0043}) {
    for (const double loss : {0.0, 0.3}) {
      std::mt19937_64 rng(5);
      std::vector<double> ta, a, tb, b;
      for (int i = 0; i < 25 * 30; ++i) ta.push_back(i * 0.04), a.push_back(Speed(i * 0.04));
      for (int i = 0; i < 50 * 30; ++i) {
        const double t = 0.007 + i * 0.02;
        if (Uniform(rng) < loss) continue;
        tb.push_back(t), b.push_back(Speed(t - true_lag));
      }
      std::string why;
      const auto est = EstimateLag(ta, a, tb, b, {}, &why);
      ASSERT_TRUE(est) << why;
      // Noise-free signals: what is left is the linear interpolation of 40-80 ms gaps at the
      // ramps' corners, symmetric in time; 0.2 ms is a seventh of what the drift on a 3 m drive
      // notices (0.07 mm/m per ms on quick.yaml).
      EXPECT_NEAR(est->lag_s, true_lag, 2e-4) << "loss " << loss << ": " << est->lag_s;
    }
  }
}

TEST(ClockSync, CrossCorrelationRecoversLatencyBelowOneSamplePeriod) {
  CheckLag(0.0373);
  CheckLag(-0.0615);
  CheckLag(0.0);
  CheckLag(0.2049);
}

TEST(ClockSync, CrossCorrelationRefusesWithoutCommonMotion) {
  std::vector<double> t, flat, other;
  for (int i = 0; i < 1000; ++i) t.push_back(i * 0.02), flat.push_back(1.0), other.push_back(Rate(i * 0.02));
  std::string why;
  EXPECT_FALSE(EstimateLag(t, flat, t, other, {}, &why));
  EXPECT_NE(why.find("correlation"), std::string::npos) << why;
  std::vector<double> short_t(t.begin(), t.begin() + 100), short_v(other.begin(), other.begin() + 100);
  EXPECT_FALSE(EstimateLag(short_t, short_v, short_t, short_v, {}, &why));  // 2 s < 5 s overlap
}

}  // namespace
}  // namespace navcal::core
