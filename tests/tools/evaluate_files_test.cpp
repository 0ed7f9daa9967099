// `navcal evaluate` on a run's own trajectory files (camera track without heading, aligned
// odometry on the camera's clock) reproduces the run's figures, in TUM and in CSV, and
// `navcal convert` carries them through an MCAP bag.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/tools/temp_root.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;

const std::string kNavcal = std::string(NAVCAL_BINARY_DIR) + "/tools/navcal";

fs::path Root() {
  static const fs::path root = test::FreshProcessDir("navcal_evaluate_files_test");
  return root;
}

int Navcal(const std::string& args) {
  const int status = std::system((kNavcal + " " + args + " >>" + (Root() / "log.txt").string() + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json Json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

class OwnFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string scenario = std::string(NAVCAL_SOURCE_DIR) + "/scenarios/quick.yaml";
    ASSERT_EQ(Navcal("run " + scenario + " --out " + (Root() / "run").string()), 0);
  }
  static void TearDownTestSuite() { fs::remove_all(Root()); }

  static void ExpectSameSegments(const std::string& ext) {
    const fs::path run = Root() / "run";
    const std::string pair = "--truth " + (run / ("trajectory_camera." + ext)).string() + " --estimate " +
                             (run / ("trajectory_odometry." + ext)).string();
    // The odometry file is already on the camera's clock: with no further latency the pairing is
    // the run's own.
    ASSERT_EQ(Navcal("evaluate " + pair + " --latency-s 0 --out " + (Root() / ("fixed_" + ext)).string()), 0);
    const auto ran = Json(run / "report.json"), again = Json(Root() / ("fixed_" + ext) / "report.json");
    // The camera track has no heading: it must not read back as heading 0.
    EXPECT_EQ(again["heading_source"], "motion");
    ASSERT_EQ(again["segments"].size(), ran["segments"].size());
    for (std::size_t i = 0; i < ran["segments"].size(); ++i) {
      const auto& a = ran["segments"][i];
      const auto& b = again["segments"][i];
      ASSERT_EQ(a["count"], b["count"]) << i;
      if (a["translation_pct"].is_null()) continue;
      // The files round positions to 1e-6 mm (CSV) or 1e-9 m (TUM): 1e-6 relative is plenty.
      EXPECT_NEAR(b["translation_pct"].get<double>(), a["translation_pct"].get<double>(),
                  1e-6 * a["translation_pct"].get<double>())
          << "segment " << a["length_m"];
    }
    // By default the residual latency is estimated; it comes with its standard error.
    ASSERT_EQ(Navcal("evaluate " + pair + " --out " + (Root() / ("auto_" + ext)).string()), 0);
    const auto automatic = Json(Root() / ("auto_" + ext) / "report.json");
    EXPECT_EQ(automatic["heading_source"], "motion");
  }
};

TEST_F(OwnFiles, TumPairReproducesTheRunsSegments) { ExpectSameSegments("tum"); }
TEST_F(OwnFiles, CsvPairReproducesTheRunsSegments) { ExpectSameSegments("csv"); }

TEST_F(OwnFiles, ConvertThroughMcapKeepsTheTrackAndItsMissingHeading) {
  const fs::path run = Root() / "run";
  ASSERT_EQ(Navcal("convert " + (run / "trajectory_camera.tum").string() + " --out " + (Root() / "cam.mcap").string()),
            0);
  ASSERT_EQ(Navcal("convert " + (Root() / "cam.mcap").string() + " --out " + (Root() / "cam.csv").string()), 0);
  std::ifstream in(Root() / "cam.csv");
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "t_s,x_mm,y_mm,theta_rad");
  EXPECT_EQ(first.back(), ',');  // heading empty: absent, not 0
  // Unknown output extensions and hostile input are one line and exit 2.
  EXPECT_EQ(Navcal("convert " + (run / "trajectory_camera.tum").string() + " --out " + (Root() / "x.bin").string()), 2);
  std::ofstream(Root() / "junk.mcap", std::ios::binary) << std::string("\x89MCAP0\r\n\x01\xff\xff", 11);
  EXPECT_EQ(Navcal("convert " + (Root() / "junk.mcap").string() + " --out " + (Root() / "y.tum").string()), 2);
  EXPECT_FALSE(fs::exists(Root() / "y.tum"));
}

}  // namespace
}  // namespace navcal::tools
