// Fuzz target: trajectory files (core/evaluation/trajectory.hpp), TUM text and, through a file,
// whatever ReadTrajectory sniffs (TUM or CSV). Accepted poses are finite with increasing times.
#include <fstream>
#include <string>

#include "core/base/input_limits.hpp"
#include "core/evaluation/trajectory.hpp"
#include "fuzz/fuzz_check.hpp"

namespace {

void CheckTrajectory(const navcal::core::Trajectory& t) {
  using navcal::core::InputLimits;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto& p = t.poses()[i];
    navcal::fuzz::CheckFinite(p.t_s, "t_s", InputLimits::kTimeS);
    navcal::fuzz::CheckFinite(p.x_m * 1000.0, "x_mm", InputLimits::kFloorMm);
    navcal::fuzz::CheckFinite(p.y_m * 1000.0, "y_mm", InputLimits::kFloorMm);
    navcal::fuzz::CheckFinite(p.theta_rad, "theta_rad");
    if (i > 0) navcal::fuzz::Check(p.t_s > t.poses()[i - 1].t_s, "increasing times");
  }
  const auto lengths = t.PathLengths();
  if (!lengths.empty()) navcal::fuzz::CheckFinite(lengths.back(), "path length");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  const std::string text = fuzz::Text(data, size);
  fuzz::ParseOrRefuse([&] { CheckTrajectory(core::ParseTumTrajectory(text, "fuzz.tum")); });
  // Without a telling extension ReadTrajectory sniffs the content: the CSV reader's turn too.
  static const std::string path = fuzz::ScratchFile("trajectory");
  std::ofstream(path, std::ios::binary) << text;
  fuzz::ParseOrRefuse([&] { CheckTrajectory(core::ReadTrajectory(path)); });
  return 0;
}
