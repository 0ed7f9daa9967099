#pragma once

namespace navcal::test {

/// True in an ASan or TSan build (GCC's macros): tests relax timing bounds and skip long runs.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

}  // namespace navcal::test
