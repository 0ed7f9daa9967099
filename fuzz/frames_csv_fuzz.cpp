// Fuzz target: a recording's frames.csv (core/io/recording.hpp), with or without pixels_crc32.
#include "core/base/input_limits.hpp"
#include "core/io/recording.hpp"
#include "fuzz/fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  fuzz::ParseOrRefuse([&] {
    for (const auto& f : core::ParseFramesCsv(fuzz::Text(data, size), "frames.csv")) {
      fuzz::Check(f.frame >= 0, "frame");
      fuzz::CheckFinite(f.t_s, "t_s", core::InputLimits::kTimeS);
      fuzz::CheckFinite(f.exposure_s, "exposure_s");
      fuzz::Check(f.exposure_s >= 0.0, "exposure_s >= 0");
    }
  });
  return 0;
}
