// Fuzz target: a recording's meta.yaml as the evaluation reads it (the nominal odometry,
// tools/pipeline/recording_evaluation.hpp). Accepted parameters are finite and positive.
#include "fuzz/fuzz_check.hpp"
#include "tools/pipeline/recording_evaluation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  fuzz::ParseOrRefuse([&] {
    const core::OdometryParameters p = tools::OdometryFromMeta(fuzz::Text(data, size));
    for (const double v : {p.left_radius_m, p.right_radius_m, p.track_m, p.counts_per_rev}) {
      fuzz::CheckFinite(v, "odometry parameter");
      fuzz::Check(v > 0.0, "odometry parameter > 0");
    }
  });
  return 0;
}
