// End to end: `navcal run scenarios/quick.yaml` writes the report docs/design.md promises, and
// `navcal evaluate` on its recording gives the same figures, twice in a row: from the detections
// a default run keeps, to the last bit; from the video `--keep-video` keeps, to rounding.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "tests/tools/navcal_cli.hpp"
#include "tests/tools/quick_run.hpp"
#include "tests/tools/temp_root.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;

fs::path Root() {
  static const fs::path root = test::FreshProcessDir("navcal_run_test");
  return root;
}

int Navcal(const std::string& args, const std::string& log) {
  std::filesystem::remove(Root() / log);
  return test::RunNavcal(args, Root() / log);
}

nlohmann::json Json(const fs::path& path) { return test::ReadJson(path); }

/// The quick run's folder, shared by every test of the build (tests/tools/quick_run.hpp): "run" is
/// the default kind (no video), "kept" the one with --keep-video.
fs::path Ran(const std::string& kind) {
  return test::CachedQuickRun(kind == "kept" ? test::QuickVideo::kKept : test::QuickVideo::kNone).dir;
}

class QuickRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (const auto video : {test::QuickVideo::kNone, test::QuickVideo::kKept}) {
      const test::CachedRun& run = test::CachedQuickRun(video);
      ASSERT_TRUE(run.ok) << test::ReadText(run.log);
    }
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }
};

TEST_F(QuickRun, ReportHasTheDesignKeys) {
  const auto j = Json(Ran("run") / "report.json");
  for (const char* key : {"calibration", "drift", "truth", "timing", "telemetry", "sync"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key : {"distance_m", "rate_mm_per_m", "rate_ci95_mm_per_m", "max_error_mm", "final_error_mm",
                          "heading_rate_deg_per_m", "time_offset_s"}) {
    EXPECT_TRUE(j["drift"].contains(key)) << key;
  }
  const auto& orders = j["calibration"]["orders"];
  ASSERT_GE(orders.size(), 4u);
  for (int t = 0; t < 4; ++t) {
    EXPECT_EQ(orders[t]["order"], t + 1);
    EXPECT_TRUE(orders[t].contains("control_rms_truth_mm"));
  }
  EXPECT_TRUE(j["calibration"]["chosen"].contains("model"));
  // The chosen model against exact control positions: the paper's best was 6.958 mm.
  EXPECT_LT(j["calibration"]["chosen"]["control_rms_truth_mm"].get<double>(), 3.0);
  EXPECT_GT(j["timing"]["frames"].get<int>(), 100);
  for (const char* f : {"report.html", "calib.yaml", "recording/detections.csv", "recording/track_events.csv",
                        "recording/frames.csv", "recording/telemetry.log", "recording/truth.csv", "recording/meta.yaml",
                        "trajectory_camera.tum", "trajectory_odometry.tum"}) {
    EXPECT_TRUE(fs::exists(Ran("run") / f)) << f;
    EXPECT_TRUE(fs::exists(Ran("kept") / f)) << f;
  }
  // The video only when asked for (~150 KB a frame).
  EXPECT_FALSE(fs::exists(Ran("run") / "recording/video.mkv"));
  EXPECT_TRUE(fs::exists(Ran("kept") / "recording/video.mkv"));
  EXPECT_EQ(j["camera"]["source"], "live");
}

// The README's headline figures for scenarios/quick.yaml: the chosen calibration against the
// exact control positions, and the camera-measured drift against the exact drift.
TEST_F(QuickRun, HeadlineFiguresAgreeWithTheExactOnes) {
  const auto j = Json(Ran("run") / "report.json");
  // Control RMS vs truth. The chosen model is fitted to 18 reference points whose floor
  // coordinates carry the tape's 1 mm noise (calibration.tape_sigma_mm): a fit with p = 12
  // parameters to n = 36 coordinates keeps sigma * sqrt(p / n) = 0.58 mm of it; the RMS over 4
  // control points (8 coordinates) stays below sqrt(26.1 / 8) = 1.8 times that with 99.9%
  // probability (chi-square, 8 degrees of freedom): 1.05 mm. Marker noise (~0.2 mm per point
  // before averaging frames) is below that rounding.
  const double control_mm = j["calibration"]["chosen"]["control_rms_truth_mm"].get<double>();
  EXPECT_LT(control_mm, 1.05);

  // Drift. Both figures come from core::EvaluateDrift with the same initial-segment alignment; they
  // differ by the camera's position error (the exact figure fits the odometry to the exact poses,
  // the measured one to the camera's: `alignment.floor_from_odom`). Bounded loosely by the fit's
  // departure from the exact start pose (quick.yaml: (500, 500) mm, heading 0):
  // A rotation error d_theta moves a point at straight-line distance r <= s from the start by
  // d_theta * r, so it changes the slope through the origin by at most d_theta (rad = m/m); a
  // constant position error d (the fit's translation error plus the camera's, the control RMS)
  // changes it by at most 1.5 d / L over a path of length L sampled evenly (sum s / sum s^2).
  const double measured = j["drift"]["rate_mm_per_m"].get<double>();
  const double exact = j["truth"]["drift_rate_mm_per_m"].get<double>();
  const double length_m = j["drift"]["distance_m"].get<double>();
  const auto& fit = j["alignment"]["floor_from_odom"];
  const double rotation_mm_per_m = std::abs(fit["theta_deg"].get<double>()) * std::numbers::pi / 180.0 * 1000.0;
  const double offset_mm = std::hypot(fit["x_mm"].get<double>() - 500.0, fit["y_mm"].get<double>() - 500.0);
  const double tolerance = rotation_mm_per_m + 1.5 * (offset_mm + control_mm) / length_m;
  EXPECT_NEAR(measured, exact, tolerance) << "rotation " << rotation_mm_per_m << " mm/m, offset " << offset_mm << " mm";
  // The exact drift is the simulated robot's own: inside the range its defaults are tuned to
  // (tests/sim/robot_simulation_test.cpp: 1.5..4 mm/m on long drives; a 3 m loop varies more).
  EXPECT_GT(exact, 0.5);
  EXPECT_LT(exact, 4.0);
  // The paper's Table 3 is not quick.yaml's: no paper figures in its report.
  EXPECT_EQ(j.dump().find("paper_control_rms_mm"), std::string::npos);
}

TEST(QuickSeeds, DriftIntervalsCoverTheExactDrift) {
  // Issue 16: on a 3 m drive the 95 % interval must hold the exact figure (same definition, exact
  // poses) on seeds 1-5. Its terms: block bootstrap, alignment jackknife, time offset, and the
  // floor model's error, the largest here (0.12-0.26 mm/m, from the model's refits). The
  // seeds are fixed, so this is a regression check on these five, not a probability: all five
  // covered once the calibration share came from refits (before, with first-order draws, seed 1
  // missed by 0.015 mm/m and the five standardised errors' squares summed to 11.4).
  // An interval can cover by being too wide, so its width is checked too: with z = (measured -
  // exact) / (half-width / 1.96), an honest interval gives a sum of five z^2 distributed as
  // chi-square with 5 degrees of freedom, inside [0.55, 15.1] with 98 % probability. Measured 6.68
  // (z = -1.53, -0.90, +1.14, +0.82, +1.25); seeds 6-10 all cover too (docs/evaluation.md).
  const std::string scenario = std::string(NAVCAL_SOURCE_DIR) + "/scenarios/quick.yaml";
  int covered = 0;
  double z_squared = 0.0;
  for (int seed = 1; seed <= 5; ++seed) {
    const std::string out = "seed" + std::to_string(seed);
    ASSERT_EQ(Navcal("run " + scenario + " --seed " + std::to_string(seed) + " --no-keep-video --out " +
                         (Root() / out).string(),
                     out + ".log"),
              0);
    const auto j = Json(Root() / out / "report.json");
    const auto ci = j["drift"]["rate_ci95_mm_per_m"].get<std::array<double, 2>>();
    const double measured = j["drift"]["rate_mm_per_m"].get<double>();
    const double exact = j["truth"]["drift_rate_mm_per_m"].get<double>();
    const bool in = ci[0] <= exact && exact <= ci[1];
    covered += in ? 1 : 0;
    const double z = (measured - exact) / (0.5 * (ci[1] - ci[0]) / 1.96);
    z_squared += z * z;
    std::printf("seed %d: %.3f [%.3f, %.3f] exact %.3f z %+.2f %s\n", seed, measured, ci[0], ci[1], exact, z,
                in ? "covered" : "NOT covered");
    EXPECT_TRUE(j["drift"]["rate_calibration_std_mm_per_m"].is_number()) << "seed " << seed;
    fs::remove_all(Root() / out);
  }
  EXPECT_EQ(covered, 5);
  EXPECT_GT(z_squared, 0.55) << "intervals wider than their errors call for";
  EXPECT_LT(z_squared, 15.1) << "intervals narrower than their errors call for";
}

std::string Text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string EvaluateArgs(const fs::path& recording, const std::string& out, const std::string& run = "run") {
  return "evaluate --recording " + recording.string() + " --calib " + (Ran(run) / "calib.yaml").string() + " --out " +
         (Root() / out).string();
}

// report.json without what only `run` writes (calibration, truth, timing, ...) or only `evaluate`
// (inputs), and without camera.source, which says where each took the markers from.
nlohmann::json Comparable(nlohmann::json j) {
  for (const char* key : {"calibration", "truth", "timing", "radio", "field", "scenario_name", "seed", "inputs"})
    j.erase(key);
  j["camera"].erase("source");
  for (auto& robot : j["robots"]) robot.erase("truth");  // the run's exact figures, which a recording has not
  return j;
}

TEST_F(QuickRun, EvaluatingTheRecordingReproducesTheRunTwice) {
  // A default run keeps no video: evaluate maps the markers its tracker recorded, which hold every
  // bit of the run's own, so every figure of report.json and every written file is the run's.
  ASSERT_EQ(Navcal(EvaluateArgs(Ran("run") / "recording", "e1"), "e1.log"), 0) << Text(Root() / "e1.log");
  ASSERT_EQ(Navcal(EvaluateArgs(Ran("run") / "recording", "e2"), "e2.log"), 0);
  EXPECT_NE(Text(Root() / "e1.log").find("camera: the recorded detections"), std::string::npos)
      << Text(Root() / "e1.log");
  const auto run = Json(Ran("run") / "report.json");
  const auto e1 = Json(Root() / "e1/report.json");
  const auto e2 = Json(Root() / "e2/report.json");
  EXPECT_EQ(e1["camera"]["source"], "detections");
  EXPECT_EQ(e1, e2) << "the same recording evaluated twice";
  ASSERT_TRUE(run["drift"]["rate_mm_per_m"].is_number());
  const auto ran = Comparable(run), again = Comparable(e1);
  for (const char* key : {"drift", "sync", "alignment", "segments", "samples", "camera", "telemetry"})
    EXPECT_EQ(again[key], ran[key]) << key;  // named first, so that a failure says which
  EXPECT_EQ(again, ran);
  ASSERT_GT(Text(Ran("run") / "errors.csv").size(), 1000u);  // equal files of nothing prove nothing
  for (const char* file : {"errors.csv", "trajectory_camera.csv", "trajectory_camera.tum", "trajectory_odometry.csv",
                           "trajectory_odometry.tum"})
    EXPECT_EQ(Text(Root() / "e1" / file), Text(Ran("run") / file)) << file;
}

TEST_F(QuickRun, AKeptVideoIsWhatEvaluateUsesAndBothSourcesGiveTheRunsFigures) {
  const fs::path recording = Ran("kept") / "recording";
  const auto run = Json(Ran("kept") / "report.json");
  ASSERT_EQ(Navcal(EvaluateArgs(recording, "kv", "kept"), "kv.log"), 0);
  EXPECT_NE(Text(Root() / "kv.log").find("camera: markers detected anew in the recording's video"), std::string::npos)
      << Text(Root() / "kv.log");
  const auto video = Json(Root() / "kv/report.json");
  EXPECT_EQ(video["camera"]["source"], "video");
  // The video is lossless and quick.yaml's detector is the default one: the same markers, but
  // frames.csv's 6-decimal times (the run has the exact ones) move figures by rounding.
  EXPECT_NEAR(video["drift"]["rate_mm_per_m"].get<double>(), run["drift"]["rate_mm_per_m"].get<double>(), 1e-6);
  EXPECT_NEAR(video["drift"]["max_error_mm"].get<double>(), run["drift"]["max_error_mm"].get<double>(), 1e-6);
  ASSERT_EQ(Navcal(EvaluateArgs(recording, "kd", "kept") + " --camera-source detections", "kd.log"), 0);
  const auto detections = Json(Root() / "kd/report.json");
  EXPECT_EQ(detections["camera"]["source"], "detections");
  EXPECT_EQ(Comparable(detections), Comparable(run));
  // Asked for a video the recording does not have: one line, exit 2, no report.
  EXPECT_EQ(Navcal(EvaluateArgs(Ran("run") / "recording", "nv") + " --camera-source video", "nv.log"), 2);
  EXPECT_NE(Text(Root() / "nv.log").find("no video.mkv"), std::string::npos) << Text(Root() / "nv.log");
  EXPECT_FALSE(fs::exists(Root() / "nv/report.json"));
}

// A copy of a run's recording ("run": detections only, "kept": with its video) to damage.
fs::path CopyOfRecording(const std::string& name, const std::string& run = "run") {
  const fs::path copy = Root() / name;
  fs::remove_all(copy);
  fs::copy(Ran(run) / "recording", copy, fs::copy_options::recursive);
  return copy;
}

TEST_F(QuickRun, ARecordingCutToOneAndAHalfSecondsIsTooShortToAlign) {
  // What a capture killed early leaves: frames.csv of the first 1.5 s (the detections go on and
  // are dropped past its end). It used to crash (SIGSEGV writing the trajectory of an alignment
  // that was not there).
  const fs::path cut = CopyOfRecording("cut");
  std::istringstream in(Text(cut / "frames.csv"));
  std::string line, kept;
  std::getline(in, line);
  kept = line + "\n";
  double first = -1.0;
  while (std::getline(in, line)) {
    const double t = std::stod(line.substr(line.find(',') + 1));
    if (first < 0) first = t;
    if (t - first <= 1.5) kept += line + "\n";
  }
  std::ofstream(cut / "frames.csv", std::ios::trunc) << kept;
  EXPECT_EQ(Navcal(EvaluateArgs(cut, "cut_eval"), "cut.log"), 2) << Text(Root() / "cut.log");
  const std::string log = Text(Root() / "cut.log");
  EXPECT_NE(log.find("too short to align: 1.5 s of track, needs 3.0"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(Root() / "cut_eval/report.json")) << "a report of a failed evaluation";
}

TEST_F(QuickRun, FlippedVideoBytesAreCountedNotMeasured) {
  // 200 bytes flipped in the middle of the video: the frames they damage fail frames.csv's pixel
  // checksums and count as corrupt; before, they passed as data (detection rate 22 %).
  const fs::path damaged = CopyOfRecording("damaged", "kept");
  std::string bytes = Text(damaged / "video.mkv");
  for (int k = 0; k < 200; ++k)
    bytes[bytes.size() / 3 + static_cast<std::size_t>(k) * 997 % (bytes.size() / 3)] ^= static_cast<char>(0xFF);
  std::ofstream(damaged / "video.mkv", std::ios::binary | std::ios::trunc) << bytes;
  const int status = Navcal(EvaluateArgs(damaged, "damaged_eval"), "damaged.log");
  ASSERT_TRUE(status == 0 || status == 2) << Text(Root() / "damaged.log");
  if (status == 0) {
    const auto camera = Json(Root() / "damaged_eval/report.json")["camera"];
    EXPECT_GT(camera["corrupt_frames"].get<int>(), 0) << camera;
  }
}

// `lines` of `text`, 1-based line `line` replaced by `by`.
std::string WithLine(const std::string& text, std::size_t line, const std::string& by) {
  std::istringstream in(text);
  std::string out, l;
  for (std::size_t n = 1; std::getline(in, l); ++n) out += (n == line ? by : l) + "\n";
  return out;
}

TEST_F(QuickRun, ADamagedDetectionsFileIsOneLineNamingFileAndLineAndExit2) {
  const fs::path damaged = CopyOfRecording("damaged_detections");
  const std::string text = Text(damaged / "detections.csv");
  std::ofstream(damaged / "detections.csv", std::ios::trunc) << WithLine(text, 10, "9,0.35,1,32O.5,240,5,5,21,255,,,");
  EXPECT_EQ(Navcal(EvaluateArgs(damaged, "damaged_detections_eval"), "damaged_detections.log"), 2);
  const std::string log = Text(Root() / "damaged_detections.log");
  EXPECT_NE(log.find((damaged / "detections.csv").string() + ":10: column 'px': '32O.5' is not a finite number"),
            std::string::npos)
      << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_FALSE(fs::exists(Root() / "damaged_detections_eval/report.json"));
  // Cut inside its last line (a kill): that line is dropped, the rest evaluates.
  std::ofstream(damaged / "detections.csv", std::ios::trunc) << text.substr(0, text.size() - 7);
  EXPECT_EQ(Navcal(EvaluateArgs(damaged, "cut_detections_eval"), "cut_detections.log"), 0)
      << Text(Root() / "cut_detections.log");
  const auto cut = Json(Root() / "cut_detections_eval/report.json");
  EXPECT_EQ(cut["camera"]["detections"].get<int>(),
            Json(Ran("run") / "report.json")["camera"]["detections"].get<int>() - 1);
  // Neither video nor detections: not a recording.
  fs::remove(damaged / "detections.csv");
  EXPECT_EQ(Navcal(EvaluateArgs(damaged, "neither_eval"), "neither.log"), 2);
  EXPECT_NE(Text(Root() / "neither.log").find("neither video.mkv nor detections.csv"), std::string::npos)
      << Text(Root() / "neither.log");
}

TEST(Faults, ARouteCornerOnTheFieldsEdgeEndsWithExit2) {
  // The route: the corner (500, 0) mm lies on the field's edge, the robot never gets
  // there. It used to drive on for up to 4 simulated hours; now the leg's time (2 x 1.41 m at
  // 0.35 m/s + 10 s) runs out and the run names the waypoint.
  fs::create_directories(Root());  // QuickRun removed it when it ended
  std::string scenario = Text(fs::path(NAVCAL_SOURCE_DIR) / "scenarios/quick.yaml");
  const std::string route = "route_y_mm: [500, 500, 1000, 1000, 500]";
  ASSERT_NE(scenario.find(route), std::string::npos);
  scenario.replace(scenario.find(route), route.size(), "route_y_mm: [500, 500, 1000, 0, 500]");
  const fs::path file = Root() / "edge.yaml";
  std::ofstream(file) << scenario;
  EXPECT_EQ(Navcal("run " + file.string() + " --out " + (Root() / "edge").string(), "edge.log"), 2);
  const std::string log = Text(Root() / "edge.log");
  EXPECT_NE(log.find(file.string() + ": drive.route_x_mm/route_y_mm[3]: route waypoint 3 (500, 0) mm not reached"),
            std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(Root() / "edge/report.json"));
  EXPECT_NE(Text(Root() / "edge/recording/meta.yaml").find("failed: true"), std::string::npos);
}

TEST(Faults, AbsurdReferencePointIsBadInputNamingLineAndColumn) {
  fs::create_directories(Root());
  const fs::path table = Root() / "absurd.csv";
  std::ofstream(table) << Text(fs::path(NAVCAL_SOURCE_DIR) / "docs/examples/reference_table.csv")
                       << "X1,5,5,1e308,10\n";
  EXPECT_EQ(
      Navcal("calibrate --points " + table.string() + " --out " + (Root() / "absurd.yaml").string(), "absurd.log"), 2);
  const std::string log = Text(Root() / "absurd.log");
  EXPECT_NE(log.find("column 'x_mm': 1e308 is out of range"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(Root() / "absurd.yaml"));
}

}  // namespace
}  // namespace navcal::tools
