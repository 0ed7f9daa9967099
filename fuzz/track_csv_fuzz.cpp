// Fuzz target: a track file (core/io/track_csv.hpp). Accepted rows are finite and in range, and
// the writer's text of them reads back to the same number of rows.
#include "core/base/input_limits.hpp"
#include "core/io/track_csv.hpp"
#include "fuzz/fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  fuzz::ParseOrRefuse([&] {
    const auto rows = core::ParseTrackCsv(fuzz::Text(data, size), "fuzz.csv");
    core::TrackCsvWriter writer;
    for (const auto& r : rows) {
      fuzz::Check(r.frame >= 0, "frame");
      fuzz::CheckFinite(r.t_s, "t_s", core::InputLimits::kTimeS);
      fuzz::CheckFinite(r.px, "px", core::InputLimits::kPixel);
      fuzz::CheckFinite(r.py, "py", core::InputLimits::kPixel);
      if (r.heading_deg) fuzz::CheckFinite(*r.heading_deg, "heading_deg", 360.0);
      writer.Add(r);
    }
    fuzz::Check(core::ParseTrackCsv(writer.Text(), "written.csv").size() == rows.size(), "write/read round trip");
  });
  return 0;
}
