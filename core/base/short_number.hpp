#pragma once

#include <cstdio>
#include <string>

namespace navcal::core {

/// A number in a message, to three significant digits ("%.3g": 0.05, 1.5e+03).
inline std::string ShortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace navcal::core
