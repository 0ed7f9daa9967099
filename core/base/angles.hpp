#pragma once

#include <numbers>

namespace navcal::core {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;        ///< one turn, radians
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;  ///< degrees in a radian

}  // namespace navcal::core
