#include "sim/robot/imu.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace navcal::sim {
namespace {

// Non-overlapping Allan deviation of rate samples at cluster time m * period.
double AllanDeviation(const std::vector<double>& rate, std::size_t m) {
  std::vector<double> means;
  for (std::size_t i = 0; i + m <= rate.size(); i += m) {
    double sum = 0.0;
    for (std::size_t j = 0; j < m; ++j) sum += rate[i + j];
    means.push_back(sum / static_cast<double>(m));
  }
  double sum = 0.0;
  for (std::size_t k = 1; k < means.size(); ++k) sum += (means[k] - means[k - 1]) * (means[k] - means[k - 1]);
  return std::sqrt(sum / (2.0 * static_cast<double>(means.size() - 1)));
}

TEST(Imu, GyroWhiteNoiseHasTheConfiguredDensity) {
  ImuConfig config;
  config.gyro.bias_drift_sigma = 0.0;  // white noise only: ADEV(tau) = N / sqrt(tau)
  const double period = 1.0 / config.rate_hz;
  Imu imu(config, 42);
  std::vector<double> rate;
  const int samples = static_cast<int>(1000.0 / period);  // 1000 s: 1000 clusters of 1 s
  rate.reserve(static_cast<std::size_t>(samples));
  for (int i = 0; i < samples; ++i) rate.push_back(imu.Sample(0.0, 0.0, 0.0).gyro_z_rad_s);
  const double adev = AllanDeviation(rate, static_cast<std::size_t>(std::lround(1.0 / period)));
  // 10 %: the bound; with 1000 clusters the estimate's own spread is 1/sqrt(2 * 999) = 2.2 %.
  EXPECT_NEAR(adev, config.gyro.noise_density, 0.1 * config.gyro.noise_density);
}

TEST(Imu, BiasScaleSaturationAndQuantisation) {
  ImuAxisConfig axis;
  axis.bias_sigma = 0.01;
  axis.scale_sigma = 0.01;
  axis.resolution = 0.001;
  axis.saturation = 2.0;
  NoisyAxis a(axis, 0.005, 7, "test.axis");
  const double out = a.Sample(1.0);
  // No white noise, no drift: exactly the quantised (1 + scale) * 1 + bias.
  EXPECT_NEAR(out, std::round(((1.0 + a.scale()) + a.bias()) / 0.001) * 0.001, 1e-12);
  EXPECT_NE(a.bias(), 0.0);
  EXPECT_DOUBLE_EQ(a.Sample(100.0), 2.0);
  EXPECT_DOUBLE_EQ(a.Sample(-100.0), -2.0);
  EXPECT_NEAR(std::remainder(a.Sample(0.3), 0.001), 0.0, 1e-12);
}

TEST(Imu, StreamsAreSeededPerAxis) {
  ImuConfig config;
  Imu a(config, 5), b(config, 5), c(config, 6);
  const ImuSample sa = a.Sample(0.1, 0.2, 0.3), sb = b.Sample(0.1, 0.2, 0.3), sc = c.Sample(0.1, 0.2, 0.3);
  EXPECT_EQ(sa.gyro_z_rad_s, sb.gyro_z_rad_s);
  EXPECT_EQ(sa.accel_y_m_s2, sb.accel_y_m_s2);
  EXPECT_NE(sa.gyro_z_rad_s, sc.gyro_z_rad_s);
  EXPECT_NE(sa.accel_x_m_s2 - 0.2, sa.accel_y_m_s2 - 0.3);  // the axes draw different numbers
}

}  // namespace
}  // namespace navcal::sim
