#pragma once

namespace navcal::core {

/// The sums of the slope through the origin k = sum s e / sum s^2, kept as samples arrive: the
/// one definition behind core::SlopeThroughOrigin (drift, heading drift) and the live comparison's
/// running drift rate.
struct SlopeSums {
  double se = 0.0;  ///< sum of s e
  double ss = 0.0;  ///< sum of s^2
  void Add(double s, double e) {
    se += s * e;
    ss += s * s;
  }
  /// k, or 0 while sum s^2 is 0.
  double Slope() const { return ss > 0.0 ? se / ss : 0.0; }
};

}  // namespace navcal::core
