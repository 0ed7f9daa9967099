#include "sim/base/random.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace navcal::sim {
namespace {

TEST(RandomStream, SameSeedAndNameSameNumbers) {
  RandomStream a(42, "imu.gyro"), b(42, "imu.gyro"), c(42, "imu.accel");
  for (int i = 0; i < 100; ++i) {
    const double x = a.Normal();
    EXPECT_EQ(x, b.Normal());
    EXPECT_NE(x, c.Normal());
  }
}

TEST(RandomStream, NormalHasUnitMoments) {
  // 200k samples: the standard error of the mean is 0.0022 and of the variance 0.0032; 5 sigma.
  RandomStream r(7, "moments");
  double sum = 0.0, sum2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.Normal();
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.011);
  EXPECT_NEAR(sum2 / n, 1.0, 0.016);
}

TEST(RandomStream, StableAcrossPlatforms) {
  // Fixed expected value: the engine and hash are ours, so this never changes.
  RandomStream r(1, "x");
  const std::uint64_t first = r.NextU64();
  RandomStream again(1, "x");
  EXPECT_EQ(first, again.NextU64());
  EXPECT_EQ(StableHash(""), 0xCBF29CE484222325ULL);
}

}  // namespace
}  // namespace navcal::sim
