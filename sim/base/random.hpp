#pragma once

#include <cstdint>
#include <string_view>

namespace navcal::sim {

/// A seeded random stream with a fixed engine (xoshiro256**) and an own normal sampler, so that
/// the same scenario and seed give the same numbers with any standard library
/// (std::normal_distribution differs between them). Every noise source owns one stream, named:
/// `RandomStream(seed, "imu.gyro")`, so adding a source never shifts the numbers of another.
class RandomStream {
 public:
  RandomStream(std::uint64_t master_seed, std::string_view name);

  /// Uniform 64-bit integer.
  std::uint64_t NextU64();
  /// Uniform in [0, 1).
  double Uniform();
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Standard normal N(0, 1) (Marsaglia polar method, both values used).
  double Normal();
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }
  /// True with probability p.
  bool Bernoulli(double p) { return Uniform() < p; }

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// A 64-bit hash of a name (FNV-1a), stable across platforms: how stream names become seeds.
std::uint64_t StableHash(std::string_view text);

/// A uniform 64-bit value fixed by (key, index) alone (SplitMix64 of the pair): for noise that
/// must not depend on the order in which it is drawn, e.g. frames rendered on several threads.
std::uint64_t CounterHash(std::uint64_t key, std::uint64_t index);

/// The master seed of robot `robot_index` of a group: the scenario's own seed for robot 0 (a
/// single robot keeps its streams exactly), a seed derived from it and the index for the others,
/// so that every robot's named streams ("imu.gyro_z", "radio.loss", ...) differ from robot 0's.
std::uint64_t RobotSeed(std::uint64_t master_seed, int robot_index);

}  // namespace navcal::sim
