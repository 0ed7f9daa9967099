// Fault tests (docs/reliability.md, "Fault tests"): how the measured drift moves when the radio
// loses 30 % of the telemetry lines, the camera drops 10 % of its frames, the link adds latency
// and jitter, and the frame times jitter. Whole simulated runs: long (CTest label `long`).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "tests/tools/navcal_process.hpp"
#include "tests/tools/temp_root.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::ReadText;

using test::kSanitized;

fs::path Root() { return test::TestProcessDir("navcal_fault_drift_test"); }

/// A fault condition: scenario keys of `robot: radio:` and `sensor:` over the scenario's own.
struct Faults {
  std::string name;
  std::map<std::string, double> radio;   ///< robot.radio keys (sim/robot/robot_config.hpp RadioConfig)
  std::map<std::string, double> sensor;  ///< sensor keys (sim/camera/camera_config.hpp SensorConfig)
};

const Faults kBaseline{"baseline", {}, {}};
// The condition: 30 % of the lines lost on the radio, 10 % of the frames dropped.
const Faults kLossAndDrops{"loss 30 % + drops 10 %", {{"loss_probability", 0.3}}, {{"drop_probability", 0.1}}};
// Radio latency 0.1 s (default 0.008) and jitter 20 ms (default 2 ms), frame-time jitter 5 ms
// (default 1 ms).
const Faults kLatencyAndJitter{
    "latency +92 ms, jitter 20 ms, frame jitter 5 ms", {{"latency_s", 0.1}, {"jitter_s", 0.02}}, {{"jitter_s", 0.005}}};

/// `scenario` with the fault keys added: into its `robot: radio:` section if it has one, else as
/// a new `robot:` section; `sensor:` keys as a new section (neither committed scenario has one).
std::string WithFaults(const std::string& scenario, const Faults& f) {
  std::string text = scenario;
  std::string radio;
  for (const auto& [key, value] : f.radio) radio += fmt::format("    {}: {}\n", key, value);
  const std::string section = "\n  radio:\n";
  if (const std::size_t at = text.find(section); at != std::string::npos) {
    text.insert(at + section.size(), radio);
  } else if (!radio.empty()) {
    EXPECT_EQ(text.find("\nrobot:"), std::string::npos) << "a robot: section without radio:";
    text += "robot:\n  radio:\n" + radio;
  }
  if (!f.sensor.empty()) {
    EXPECT_EQ(text.find("\nsensor:"), std::string::npos);
    text += "sensor:\n";
    for (const auto& [key, value] : f.sensor) text += fmt::format("  {}: {}\n", key, value);
  }
  return text;
}

/// The figures of one run.
struct RunFigures {
  bool ok = false;
  double rate_mm_per_m = NAN;
  double ci_lo = NAN, ci_hi = NAN;
  double exact_mm_per_m = NAN;
  double time_offset_s = NAN;
  int samples = 0;
  int frames = 0;
};

struct Job {
  std::string scenario;  ///< scenarios/NAME.yaml
  Faults faults;
  std::optional<int> seed;
  RunFigures figures;
};

/// Runs the jobs two at a time (the 2-core machine), each under a deadline, and reads their reports.
void RunJobs(std::vector<Job>& jobs, std::chrono::seconds limit) {
  std::size_t next = 0;
  std::vector<std::pair<pid_t, std::size_t>> running;
  const auto start = [&](std::size_t i) {
    Job& job = jobs[i];
    const std::string tag = fmt::format("{}_{}_{}", job.scenario, i, job.seed ? *job.seed : 0);
    const fs::path file = Root() / (tag + ".yaml");
    std::ofstream(file) << WithFaults(ReadText(fs::path(NAVCAL_SOURCE_DIR) / "scenarios" / (job.scenario + ".yaml")),
                                      job.faults);
    std::vector<std::string> args = {"run", file.string(), "--out", (Root() / tag).string(), "--no-keep-video"};
    if (job.seed) args.insert(args.end(), {"--seed", std::to_string(*job.seed)});
    running.emplace_back(test::SpawnNavcal(args, Root() / (tag + ".log")), i);
  };
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && running.size() < 2) start(next++);
    const auto [pid, i] = running.front();
    running.erase(running.begin());
    const test::ChildResult c = test::WaitChild(pid, limit);
    Job& job = jobs[i];
    const std::string tag = fmt::format("{}_{}_{}", job.scenario, i, job.seed ? *job.seed : 0);
    EXPECT_FALSE(c.timed_out) << tag;
    EXPECT_EQ(c.status, 0) << tag << ":\n" << ReadText(Root() / (tag + ".log"));
    if (c.status != 0) continue;
    const auto j = nlohmann::json::parse(ReadText(Root() / tag / "report.json"));
    RunFigures& f = job.figures;
    f.ok = j["drift"]["rate_mm_per_m"].is_number();
    if (f.ok) {
      f.rate_mm_per_m = j["drift"]["rate_mm_per_m"].get<double>();
      f.ci_lo = j["drift"]["rate_ci95_mm_per_m"][0].get<double>();
      f.ci_hi = j["drift"]["rate_ci95_mm_per_m"][1].get<double>();
      f.time_offset_s = j["drift"]["time_offset_s"].get<double>();
    }
    if (j["truth"]["drift_rate_mm_per_m"].is_number())
      f.exact_mm_per_m = j["truth"]["drift_rate_mm_per_m"].get<double>();
    f.samples = j["telemetry"]["samples"].get<int>();
    f.frames = j["camera"]["frames"].get<int>();
    fs::remove_all(Root() / tag);  // the paper scenario's video alone is 700 MB
  }
}

double Change(const RunFigures& faulted, const RunFigures& base) {
  return (faulted.rate_mm_per_m - base.rate_mm_per_m) / base.rate_mm_per_m;
}

std::string Row(const Job& job, const RunFigures& base) {
  const RunFigures& f = job.figures;
  return fmt::format(
      "FAULT drift {} seed {} | {} | {:.3f} mm/m [{:.3f}, {:.3f}] | {:+.2f} % | exact {:.3f} | offset {:.4f} s "
      "| {} samples | {} frames",
      job.scenario, job.seed ? std::to_string(*job.seed) : "file", job.faults.name, f.rate_mm_per_m, f.ci_lo, f.ci_hi,
      100.0 * Change(f, base), f.exact_mm_per_m, f.time_offset_s, f.samples, f.frames);
}

// The paper's 185 s drive (38.6 m): the bound, under 5 % change for 30 % loss plus 10 %
// drops (measured: 0.3 %); the same bound for latency and jitter. About a minute here.
TEST(DriftUnderFaults, PaperScenarioMovesLessThanFivePercent) {
  if (kSanitized) GTEST_SKIP() << "three 185 s simulated runs take longer than the test timeout under sanitizers";
  std::vector<Job> jobs = {{"paper_2017", kBaseline, std::nullopt, {}},
                           {"paper_2017", kLossAndDrops, std::nullopt, {}},
                           {"paper_2017", kLatencyAndJitter, std::nullopt, {}}};
  RunJobs(jobs, 400s);
  const RunFigures& base = jobs[0].figures;
  ASSERT_TRUE(base.ok);
  for (const Job& job : jobs) {
    ASSERT_TRUE(job.figures.ok) << job.faults.name;
    std::cout << Row(job, base) << "\n";
  }
  EXPECT_LT(std::abs(Change(jobs[1].figures, base)), 0.05) << Row(jobs[1], base);
  EXPECT_LT(std::abs(Change(jobs[2].figures, base)), 0.05) << Row(jobs[2], base);
  // The faults were there: 30 % of the lines and 10 % of the frames gone (binomial spreads of
  // 0.5 % and 0.5 % on 8,700 lines and 4,350 frames: 2 % either way is beyond 4 sigma).
  EXPECT_NEAR(static_cast<double>(jobs[1].figures.samples) / base.samples, 0.7, 0.02);
  EXPECT_NEAR(static_cast<double>(jobs[1].figures.frames) / base.frames, 0.9, 0.02);
}

// The quick scenario's 3 m loop (seeds 1-3): the bound of 5 % for 30 % loss plus 10 %
// drops (measured: -2.5, +0.6, -0.7 %), that the faults are applied, and that the clock sync
// follows the added latency. Latency and jitter are reported, not bounded (-2.9 to +0.9 %).
TEST(DriftUnderFaults, QuickScenarioMovesLessThanFivePercentUnderLossAndDrops) {
  std::vector<Job> jobs;
  for (const int seed : {1, 2, 3}) {
    for (const Faults& f : {kBaseline, kLossAndDrops, kLatencyAndJitter}) jobs.push_back({"quick", f, seed, {}});
  }
  RunJobs(jobs, 300s);
  for (std::size_t i = 0; i < jobs.size(); i += 3) {
    const RunFigures& base = jobs[i].figures;
    ASSERT_TRUE(base.ok);
    for (std::size_t k = i; k < i + 3; ++k) {
      ASSERT_TRUE(jobs[k].figures.ok) << jobs[k].faults.name;
      EXPECT_TRUE(std::isfinite(jobs[k].figures.rate_mm_per_m));
      std::cout << Row(jobs[k], base) << "\n";
    }
    // 630 lines and 317 frames: 30 % and 10 % of them gone, within 5 binomial sigmas (9 % and 8 %).
    const RunFigures& lossy = jobs[i + 1].figures;
    // Losing 30 % of ~5 mm of drift's samples moves the slope by chance: the same recordings
    // thinned at random 20 times each (docs/reliability.md) move it by 1.9, 1.0 and 1.4 % (one
    // standard deviation, seeds 1-3; the largest of the 60: 4.3 %) and by -1.0 to +0.5 % on
    // average. 5 % (the bound) is 2.6 of those deviations on the worst of the three seeds.
    EXPECT_LT(std::abs(Change(lossy, base)), 0.05) << Row(jobs[i + 1], base);
    EXPECT_NEAR(static_cast<double>(lossy.samples) / base.samples, 0.7, 0.09);
    EXPECT_NEAR(static_cast<double>(lossy.frames) / base.frames, 0.9, 0.08);
    // The radio's fixed delay grew by 92 ms: the measured time offset (reference = estimate +
    // offset) moves by it. The clock fit follows the lines of least delay (the lower hull), so the
    // added jitter moves it little (measured: under 1 ms); 10 ms covers that and the offset's own
    // error on a 3 m drive.
    const RunFigures& late = jobs[i + 2].figures;
    EXPECT_NEAR(late.time_offset_s - base.time_offset_s, -0.092, 0.01) << Row(jobs[i + 2], base);
  }
}

}  // namespace
}  // namespace navcal::tools
