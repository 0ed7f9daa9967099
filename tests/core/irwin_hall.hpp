#pragma once

#include <cstdint>
#include <random>

namespace navcal::core {

/// A standard normal draw, approximately: the sum of 12 uniforms minus 6 (Irwin-Hall; tails cut
/// at 6 sigma). Spelled out rather than std::normal_distribution so that the draws, and the test
/// figures tuned on them, are the same with every standard library.
inline double Gauss(std::mt19937_64& rng) {
  double z = -6.0;
  for (int j = 0; j < 12; ++j) z += static_cast<double>(rng() >> 11) / 9007199254740992.0;
  return z;
}

}  // namespace navcal::core
