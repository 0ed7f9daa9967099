// Fuzz target: a reference table (core/calibration/reference_table.hpp). Refusals are InputError;
// accepted points are finite and within InputLimits.
#include "core/base/input_limits.hpp"
#include "core/calibration/reference_table.hpp"
#include "fuzz/fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  fuzz::ParseOrRefuse([&] {
    for (const auto& p : core::ParseReferenceTable(fuzz::Text(data, size), "fuzz.csv")) {
      fuzz::Check(!p.id.empty(), "point id");
      fuzz::CheckFinite(p.pixel_in_image.x(), "px", core::InputLimits::kPixel);
      fuzz::CheckFinite(p.pixel_in_image.y(), "py", core::InputLimits::kPixel);
      fuzz::CheckFinite(p.point_in_floor_m.x() * 1000.0, "x_mm", core::InputLimits::kFloorMm);
      fuzz::CheckFinite(p.point_in_floor_m.y() * 1000.0, "y_mm", core::InputLimits::kFloorMm);
    }
  });
  return 0;
}
