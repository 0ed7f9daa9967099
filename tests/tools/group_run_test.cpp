// End to end: `navcal run scenarios/group_3.yaml` measures each of three robots against its own
// telemetry — identities found from the motion, LEDs at three heights, headings from two-LED
// markers — and `navcal evaluate` on its recording gives the same robots.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/tools/navcal_cli.hpp"
#include "tests/tools/navcal_process.hpp"
#include "tests/tools/temp_root.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;

fs::path Root() {
  static const fs::path root = test::FreshProcessDir("navcal_group_run_test");
  return root;
}

int Navcal(const std::string& args, const std::string& log) {
  std::filesystem::remove(Root() / log);
  return test::RunNavcal(args, Root() / log);
}

nlohmann::json Json(const fs::path& path) { return test::ReadJson(path); }

// What scenarios/group_3.yaml gives each robot: start position (mm), LED height (mm), wheel errors.
struct Robot {
  double start_x_mm, start_y_mm, led_height_mm, e_d;
};
const std::map<int, Robot> kRobots = {
    {1, {630, 865, 150, 1.0012}}, {2, {1915, 1161, 100, 0.9985}}, {3, {1115, 575, 200, 1.0005}}};

// The group run, made once for every test process of this build (CTest runs each test in a
// process of its own; under the sanitizers a run takes a minute): cached beside the build,
// stamped with the navcal binary and, in its name, the scenario file's time.
fs::path GroupRunDir() {
  static const fs::path dir = [] {
    const std::string scenario = std::string(NAVCAL_SOURCE_DIR) + "/scenarios/group_3.yaml";
    const auto stamp = fs::last_write_time(scenario).time_since_epoch().count();
    fs::path out;
    const bool ok = test::CachedOutput(
        "group_run_test_cache", "run_" + std::to_string(stamp),
        [&](const fs::path& d) {
          return test::RunNavcal("run " + scenario + " --out " + d.string(), Root() / "run.log") == 0;
        },
        &out);
    if (!ok) ADD_FAILURE() << "navcal run scenarios/group_3.yaml failed:\n" << test::ReadText(Root() / "run.log");
    return out;
  }();
  return dir;
}

class GroupRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { ASSERT_TRUE(fs::exists(GroupRunDir() / "report.json")); }
  static void TearDownTestSuite() { fs::remove_all(Root()); }
};

TEST_F(GroupRun, EveryRobotIsFoundAndItsCameraTrackIsItsOwnLed) {
  const auto j = Json(GroupRunDir() / "report.json");
  ASSERT_EQ(j["robots"].size(), 3u);
  std::set<int> ids, tracks;
  for (const auto& r : j["robots"]) {
    const int id = r["robot_id"].get<int>();
    ids.insert(id);
    EXPECT_EQ(r["association"]["method"], "motion");
    EXPECT_GT(r["association"]["confidence"].get<double>(), 0.99) << id;
    for (const auto& t : r["association"]["track_ids"]) EXPECT_TRUE(tracks.insert(t.get<int>()).second) << t;
    // The camera against the true LED of THIS robot: a track of another robot would be tens of
    // centimetres away (the robots never come closer than 0.37 m); the bar for LEDs at
    // 0.10, 0.15 and 0.20 m on a floor calibrated at 0.15 m is 3 mm (without the height correction
    // the 0.10 and 0.20 m LEDs are ~20 mm off 1 m from the nadir).
    const double camera_rms = r["truth"]["camera_rms_mm"].get<double>();
    EXPECT_LT(camera_rms, 3.0) << "robot " << id;
    EXPECT_DOUBLE_EQ(r["truth"]["led_height_mm"].get<double>(), kRobots.at(id).led_height_mm);
    EXPECT_TRUE(fs::exists(GroupRunDir() / "robots" / ("robot_" + std::to_string(id)) / "report.html")) << id;
  }
  EXPECT_EQ(ids, (std::set<int>{1, 2, 3}));
  // The top level is the first robot's, as a single robot's report would be.
  EXPECT_EQ(j["drift"], j["robots"][0]["drift"]);
}

TEST_F(GroupRun, EachRobotsDriftAndHeadingDriftAgreeWithItsExactOnes) {
  const auto j = Json(GroupRunDir() / "report.json");
  for (const auto& r : j["robots"]) {
    const int id = r["robot_id"].get<int>();
    const auto own = Json(GroupRunDir() / "robots" / ("robot_" + std::to_string(id)) / "report.json");
    // The single-robot bound (tests/tools/run_test.cpp, QuickRun.HeadlineFiguresAgreeWithTheExactOnes):
    // the measured and exact slopes differ by the alignment's departure from the exact start, a
    // rotation d_theta (at most d_theta in m/m) and a position error d (at most 1.5 d / L), with d
    // the fit's translation error plus the camera's own error (its RMS against the true LED).
    const double measured = r["drift"]["rate_mm_per_m"].get<double>();
    const double exact = r["truth"]["drift_rate_mm_per_m"].get<double>();
    const double length_m = r["drift"]["distance_m"].get<double>();
    const auto& fit = own["alignment"]["floor_from_odom"];
    const double rotation_mm_per_m = std::abs(fit["theta_deg"].get<double>()) * std::numbers::pi / 180.0 * 1000.0;
    const double offset_mm = std::hypot(fit["x_mm"].get<double>() - kRobots.at(id).start_x_mm,
                                        fit["y_mm"].get<double>() - kRobots.at(id).start_y_mm);
    const double camera_mm = r["truth"]["camera_rms_mm"].get<double>();
    EXPECT_NEAR(measured, exact, rotation_mm_per_m + 1.5 * (offset_mm + camera_mm) / length_m) << "robot " << id;
    // Heading drift from the two-LED marker against the exact: per frame the camera heading has
    // ~0.6 deg of noise (0.2 px centroid noise of each LED, 3.6 mm a pixel, 90 mm between them);
    // the alignment's heading, fitted over the first 3 s (75 frames), is off by ~0.07 deg, which
    // moves the slope through the origin by 1.5 * 0.07 / L (L ~ 14 m): 0.008 deg/m; 0.05 deg/m is
    // six times that.
    ASSERT_EQ(r["heading_source"], "reference") << id;
    EXPECT_NEAR(r["drift"]["heading_rate_deg_per_m"].get<double>(), r["truth"]["heading_rate_deg_per_m"].get<double>(),
                0.05)
        << "robot " << id;
  }
}

TEST_F(GroupRun, EachRobotsOdometryIsCalibratedFromItsOwnTelemetry) {
  const auto j = Json(GroupRunDir() / "report.json");
  for (const auto& r : j["robots"]) {
    const int id = r["robot_id"].get<int>();
    const auto& c = r["odometry_calibration"];
    ASSERT_TRUE(c["e_d"].is_number()) << id << ": " << c.dump();
    // E_d = right / left radius: its standard error from the two radii's (~0.03 mm of 35 mm:
    // 0.0012 relative in quadrature) is ~0.0013; the scenario's wheels differ by 0.0015..0.0027,
    // so E_d within 0.001 of the robot's own tells the robots' wheels apart.
    EXPECT_NEAR(c["e_d"].get<double>(), kRobots.at(id).e_d, 0.001) << "robot " << id;
  }
}

TEST_F(GroupRun, EvaluatingTheGroupRecordingGivesTheSameRobots) {
  // No video (keep_video: false): evaluate maps the markers the run's tracker recorded, and tells
  // the robots apart again from the telemetry log alone.
  const std::string args = "evaluate --recording " + (GroupRunDir() / "recording").string() + " --calib " +
                           (GroupRunDir() / "calib.yaml").string() + " --out " + (Root() / "again").string();
  ASSERT_EQ(Navcal(args, "again.log"), 0);
  const auto run = Json(GroupRunDir() / "report.json");
  const auto again = Json(Root() / "again/report.json");
  ASSERT_EQ(again["robots"].size(), run["robots"].size());
  for (std::size_t i = 0; i < run["robots"].size(); ++i) {
    const auto& a = run["robots"][i];
    const auto& b = again["robots"][i];
    EXPECT_EQ(b["robot_id"], a["robot_id"]);
    EXPECT_EQ(b["association"], a["association"]);
    EXPECT_EQ(b["drift"], a["drift"]) << a["robot_id"];
    EXPECT_EQ(b["odometry_calibration"], a["odometry_calibration"]) << a["robot_id"];
  }
}

}  // namespace
}  // namespace navcal::tools
