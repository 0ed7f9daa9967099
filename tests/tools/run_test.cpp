// End to end: `navcal run scenarios/quick.yaml` writes the report docs/design.md promises, and
// `navcal evaluate` on its recording gives the same figures, twice in a row.
#include <cmath>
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

#include "tests/tools/temp_root.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;

const std::string kNavcal = std::string(NAVCAL_BINARY_DIR) + "/tools/navcal";

fs::path Root() {
  static const fs::path root = test::FreshProcessDir("navcal_run_test");
  return root;
}

int Navcal(const std::string& args, const std::string& log) {
  const int status = std::system((kNavcal + " " + args + " >" + (Root() / log).string() + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json Json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class QuickRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string scenario = std::string(NAVCAL_SOURCE_DIR) + "/scenarios/quick.yaml";
    ASSERT_EQ(Navcal("run " + scenario + " --out " + (Root() / "run").string(), "run.log"), 0);
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }
};

TEST_F(QuickRun, ReportHasTheDesignKeys) {
  const auto j = Json(Root() / "run/report.json");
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
  for (const char* f : {"report.html", "calib.yaml", "recording/video.mkv", "recording/telemetry.log",
                        "recording/truth.csv", "trajectory_camera.tum", "trajectory_odometry.tum"}) {
    EXPECT_TRUE(fs::exists(Root() / "run" / f)) << f;
  }
}

// The README's headline figures for scenarios/quick.yaml: the chosen calibration against the
// exact control positions, and the camera-measured drift against the exact drift.
TEST_F(QuickRun, HeadlineFiguresAgreeWithTheExactOnes) {
  const auto j = Json(Root() / "run/report.json");
  // Control RMS vs truth. The chosen model is fitted to 18 reference points whose floor
  // coordinates carry the tape's 1 mm noise (calibration.tape_sigma_mm): a fit with p = 12
  // parameters to n = 36 coordinates keeps sigma * sqrt(p / n) = 0.58 mm of it; the RMS over 4
  // control points (8 coordinates) stays below sqrt(26.1 / 8) = 1.8 times that with 99.9%
  // probability (chi-square, 8 degrees of freedom): 1.05 mm. Marker noise (~0.2 mm per point
  // before averaging frames) is below that rounding.
  const double control_mm = j["calibration"]["chosen"]["control_rms_truth_mm"].get<double>();
  EXPECT_LT(control_mm, 1.05);

  // Drift. Both figures come from core::EvaluateDrift; they differ by where the odometry frame is
  // put and by the camera's position error. The exact figure uses the exact start pose (quick.yaml:
  // (500, 500) mm, heading 0); the measured one the initial-segment fit `alignment.floor_from_odom`.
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

TEST_F(QuickRun, EvaluatingTheRecordingReproducesTheRunTwice) {
  const std::string args = "evaluate --recording " + (Root() / "run/recording").string() + " --calib " +
                           (Root() / "run/calib.yaml").string() + " --out ";
  ASSERT_EQ(Navcal(args + (Root() / "e1").string(), "e1.log"), 0);
  ASSERT_EQ(Navcal(args + (Root() / "e2").string(), "e2.log"), 0);
  const auto run = Json(Root() / "run/report.json")["drift"];
  const auto e1 = Json(Root() / "e1/report.json");
  const auto e2 = Json(Root() / "e2/report.json");
  EXPECT_EQ(e1["drift"], e2["drift"]) << "the same recording evaluated twice";
  // The run measures the track in-process on the same lossless pixels: equal to rounding.
  EXPECT_NEAR(e1["drift"]["rate_mm_per_m"].get<double>(), run["rate_mm_per_m"].get<double>(), 1e-6);
  EXPECT_NEAR(e1["drift"]["max_error_mm"].get<double>(), run["max_error_mm"].get<double>(), 1e-6);
}

std::string Text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A copy of the run's recording to damage.
fs::path CopyOfRecording(const std::string& name) {
  const fs::path copy = Root() / name;
  fs::remove_all(copy);
  fs::copy(Root() / "run/recording", copy, fs::copy_options::recursive);
  return copy;
}

std::string EvaluateArgs(const fs::path& recording, const std::string& out) {
  return "evaluate --recording " + recording.string() + " --calib " + (Root() / "run/calib.yaml").string() + " --out " +
         (Root() / out).string();
}

TEST_F(QuickRun, ARecordingCutToOneAndAHalfSecondsIsTooShortToAlign) {
  // What a capture killed early leaves: frames.csv of the first 1.5 s (the video goes on). It
  // used to crash (SIGSEGV writing the trajectory of an alignment that was not there).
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
  const fs::path damaged = CopyOfRecording("damaged");
  std::string bytes = Text(damaged / "video.mkv");
  for (int k = 0; k < 200; ++k)
    bytes[bytes.size() / 3 + static_cast<std::size_t>(k) * 997 % (bytes.size() / 3)] ^= 0xFF;
  std::ofstream(damaged / "video.mkv", std::ios::binary | std::ios::trunc) << bytes;
  const int status = Navcal(EvaluateArgs(damaged, "damaged_eval"), "damaged.log");
  ASSERT_TRUE(status == 0 || status == 2) << Text(Root() / "damaged.log");
  if (status == 0) {
    const auto camera = Json(Root() / "damaged_eval/report.json")["camera"];
    EXPECT_GT(camera["corrupt_frames"].get<int>(), 0) << camera;
  }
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
