// End to end: `navcal run scenarios/quick.yaml` writes the report DESIGN.md promises, and
// `navcal evaluate` on its recording gives the same figures, twice in a row.
#include <cstdlib>
#include <filesystem>
#include <fstream>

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

}  // namespace
}  // namespace navcal::tools
