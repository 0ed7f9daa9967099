#pragma once
// `navcal run scenarios/quick.yaml`, made once for every test process of a build and shared by the
// end-to-end tests that read a run's outputs (run, evaluate, track, fault tests): CTest runs each
// test in a process of its own, and under the sanitizers one quick run takes 15-30 s. Tests read
// the cached folder and never write into it (they copy what they damage).

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/tools/navcal_process.hpp"

namespace navcal::test {

/// Which kind of run: the default one (no video: detections only) or one with `--keep-video`.
enum class QuickVideo { kNone, kKept };

/// A cached quick run: its folder, whether it was made, how long it took when it was made.
struct CachedRun {
  std::filesystem::path dir;
  std::filesystem::path log;  ///< navcal's output when the run was made
  bool ok = false;
  double wall_s = 5.0;  ///< wall time of the run on this machine when it was made, seconds
  std::filesystem::path recording() const { return dir / "recording"; }
  std::filesystem::path calib() const { return dir / "calib.yaml"; }
  std::filesystem::path video() const { return recording() / "video.mkv"; }
};

inline const std::string& QuickScenario() {
  static const std::string path = std::string(NAVCAL_SOURCE_DIR) + "/scenarios/quick.yaml";
  return path;
}

/// The quick run of `video`'s kind, made at most once per build (CachedOutput: stamped with the
/// navcal binary; the scenario file's time is in the name, so an edited scenario makes a new one).
inline const CachedRun& CachedQuickRun(QuickVideo video) {
  namespace fs = std::filesystem;
  const auto make = [](QuickVideo kind) {
    CachedRun r;
    const std::string stamp = std::to_string(fs::last_write_time(QuickScenario()).time_since_epoch().count());
    const std::string name = (kind == QuickVideo::kKept ? "kept_" : "no_video_") + stamp;
    r.log = fs::path(NAVCAL_BINARY_DIR) / "tests" / "quick_run_cache" / (name + ".log");
    r.ok = CachedOutput(
        "quick_run_cache", name,
        [&](const fs::path& dir) {
          const auto start = std::chrono::steady_clock::now();
          // quick.yaml keeps its video (keep_video: true): --no-keep-video makes the default kind.
          const ChildResult c = RunNavcal({"run", QuickScenario(), "--out", dir.string(),
                                           kind == QuickVideo::kKept ? "--keep-video" : "--no-keep-video"},
                                          r.log);
          const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
          std::ofstream(dir / "wall_s.txt") << took.count() << "\n";
          return c.status == 0;
        },
        &r.dir);
    std::ifstream(r.dir / "wall_s.txt") >> r.wall_s;
    return r;
  };
  if (video == QuickVideo::kKept) {
    static const CachedRun kept = make(QuickVideo::kKept);
    return kept;
  }
  static const CachedRun none = make(QuickVideo::kNone);
  return none;
}

}  // namespace navcal::test
