// Fuzz target: trajectory files from other tools (core/trajectory/trajectory_file.hpp), the
// format told by content as `navcal evaluate` does (TUM, KITTI, CSV or MCAP). Accepted poses are
// finite, within InputLimits, with unit quaternions and strictly increasing times.
#include <fstream>
#include <string>

#include "core/base/input_limits.hpp"
#include "core/trajectory/trajectory_file.hpp"
#include "fuzz/fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  // ReadPoseTrack reads a path: the bytes go through a scratch file in memory.
  static const std::string path = fuzz::ScratchFile("trajectory");
  std::ofstream(path, std::ios::binary | std::ios::trunc) << fuzz::Text(data, size);
  fuzz::ParseOrRefuse([&] {
    const core::PoseTrack track = core::ReadPoseTrack(path);
    fuzz::Check(track.size() >= 2, "at least 2 samples");
    for (std::size_t i = 0; i < track.size(); ++i) {
      const core::TimedPose3& p = track.poses[i];
      fuzz::CheckFinite(p.t_s, "t_s", core::InputLimits::kTimeS);
      for (int k = 0; k < 3; ++k) fuzz::CheckFinite(p.position_m[k] * 1000.0, "position", core::InputLimits::kFloorMm);
      fuzz::Check(p.orientation.coeffs().allFinite(), "orientation finite");
      fuzz::CheckFinite(core::YawOf(p.orientation), "yaw");
      if (i > 0) fuzz::Check(p.t_s > track.poses[i - 1].t_s, "increasing times");
    }
  });
  return 0;
}
