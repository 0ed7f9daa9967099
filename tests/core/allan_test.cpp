#include "core/evaluation/allan.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace navcal::core {
namespace {

TEST(Allan, WhiteRateNoiseFallsAsOneOverRootTau) {
  // MPU-6050-like: 0.005 deg/s/sqrt(Hz) = 8.7e-5 rad/s/sqrt(Hz) at 100 Hz for 1000 s.
  const double density = 8.7e-5, rate_hz = 100.0, period = 1.0 / rate_hz;
  const double sigma_d = density * std::sqrt(rate_hz);  // discrete white noise per sample
  std::mt19937_64 rng(9);
  std::vector<double> w;
  for (int i = 0; i < 100000; ++i) {
    double z = -6.0;
    for (int j = 0; j < 12; ++j) z += static_cast<double>(rng() >> 11) / 9007199254740992.0;
    w.push_back(0.01 + sigma_d * z);  // a constant bias does not change the Allan deviation
  }
  const auto curve = AllanDeviation(w, period);
  ASSERT_GT(curve.size(), 20u);
  for (const auto& p : curve) {
    if (p.tau_s > 10.0) break;  // relative scatter ~1/sqrt(2 (N/m - 1)): 7% at 10 s
    // sigma(tau) = N / sqrt(tau); 10% covers the estimator's scatter up to tau = 30 s.
    EXPECT_NEAR(p.adev, density / std::sqrt(p.tau_s), 0.1 * density / std::sqrt(p.tau_s)) << p.tau_s;
  }
  const auto noise = GyroNoiseFromAllan(curve);
  ASSERT_TRUE(noise.angle_random_walk);
  EXPECT_NEAR(*noise.angle_random_walk, density, 0.05 * density);
}

TEST(Allan, ARateRampRisesAsRampTimesTauOverRootTwo) {
  // A linear rate ramp R t has sigma(tau) = R tau / sqrt(2) exactly (the +1 slope of a rate
  // ramp); the tolerance is rounding in the cluster sums of 20,000 samples.
  const double ramp = 1e-4, period = 0.01;
  std::vector<double> w;
  for (int i = 0; i < 20000; ++i) w.push_back(ramp * i * period);
  const auto curve = AllanDeviation(w, period);
  ASSERT_GT(curve.size(), 10u);  // an empty curve must not pass
  EXPECT_GE(curve.back().tau_s, 10.0);
  for (const auto& p : curve) EXPECT_NEAR(p.adev, ramp * p.tau_s / std::sqrt(2.0), 1e-9 + 1e-6 * p.adev);
}

TEST(Allan, TooShortGivesNothing) { EXPECT_TRUE(AllanDeviation({1.0, 2.0}, 0.01).empty()); }

}  // namespace
}  // namespace navcal::core
