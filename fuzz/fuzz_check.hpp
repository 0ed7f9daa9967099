#pragma once

// The invariants every parser's fuzz target asserts. A violation aborts, which libFuzzer reports
// as a crash with the input that caused it; so does any exception other than core::InputError.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

#include "core/base/error.hpp"

namespace navcal::fuzz {

/// Aborts with a message when `ok` is false.
inline void Check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz invariant violated: %s\n", what);
  std::abort();
}

/// A parsed number must be finite (never NaN or inf) and within `limit`.
inline void CheckFinite(double value, const char* what, double limit = 1e300) {
  Check(std::isfinite(value) && std::abs(value) <= limit, what);
}

/// The fuzzer's bytes as text.
inline std::string Text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// A file for parsers that only read paths: in memory (/dev/shm) where there is one, since a
/// disk-backed /tmp holds a target to a few hundred executions a second.
inline std::string ScratchFile(const std::string& tag) {
  const char* dir = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  return std::string(dir) + "/navcal_" + tag + "_fuzz_" + std::to_string(::getpid());
}

/// Runs `parse`; bad input may only be refused as core::InputError, whose message must be one
/// printable line.
template <typename Parse>
void ParseOrRefuse(Parse&& parse) {
  try {
    parse();
  } catch (const core::InputError& e) {
    const std::string message = e.what();
    Check(!message.empty(), "an InputError without a message");
    for (const char c : message) Check(c != '\n' && c != '\r' && c != '\0', "an InputError message is not one line");
  }
}

}  // namespace navcal::fuzz
