// `navcal evaluate` on a run's own trajectory files (camera track without heading, aligned
// odometry on the camera's clock) reproduces the run's figures, in TUM and in CSV, and
// `navcal convert` carries them through an MCAP bag; `navcal map` applies a run's calibration.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/tools/navcal_cli.hpp"
#include "tests/tools/quick_run.hpp"
#include "tests/tools/temp_root.hpp"

namespace navcal::tools {
namespace {

namespace fs = std::filesystem;

fs::path Root() {
  static const fs::path root = test::FreshProcessDir("navcal_evaluate_files_test");
  return root;
}

int Navcal(const std::string& args) { return test::RunNavcal(args, Root() / "log.txt"); }

nlohmann::json Json(const fs::path& path) { return test::ReadJson(path); }

/// `navcal run scenarios/quick.yaml`, shared by the build's tests (tests/tools/quick_run.hpp).
const test::CachedRun& Quick() { return test::CachedQuickRun(test::QuickVideo::kNone); }

class OwnFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { ASSERT_TRUE(Quick().ok) << test::ReadText(Quick().log); }
  static void TearDownTestSuite() { fs::remove_all(Root()); }

  static void ExpectSameSegments(const std::string& ext) {
    const fs::path run = Quick().dir;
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
    EXPECT_EQ(again["samples"]["duplicates_dropped"], 0);
    EXPECT_EQ(again["segments_summary"]["definition"], "navcal");
    EXPECT_EQ(again["plane"]["fitted"], false);
    // By default the residual latency is estimated; it comes with its standard error.
    ASSERT_EQ(Navcal("evaluate " + pair + " --out " + (Root() / ("auto_" + ext)).string()), 0);
    const auto automatic = Json(Root() / ("auto_" + ext) / "report.json");
    EXPECT_EQ(automatic["heading_source"], "motion");
    EXPECT_TRUE(automatic["sync"].contains("latency_std_s"));
  }
};

TEST_F(OwnFiles, TumPairReproducesTheRunsSegments) { ExpectSameSegments("tum"); }
TEST_F(OwnFiles, CsvPairReproducesTheRunsSegments) { ExpectSameSegments("csv"); }

TEST_F(OwnFiles, ConvertThroughMcapKeepsTheTrackAndItsMissingHeading) {
  const fs::path run = Quick().dir;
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

TEST(EvaluateFiles, KittiPairAndANonPlanarTruthFromTheCommandLine) {
  // KITTI poses written here: a 300 m arc in the camera's x-z plane, the estimate 1% long.
  std::ofstream gt(Root() / "gt.txt"), est(Root() / "est.txt");
  char line[256];
  for (int k = 0; k <= 300; ++k) {
    const double a = 0.003 * k, c = std::cos(a), s = std::sin(a);
    // Rotation about the camera's y axis by a, position on a circle of radius 333 m in x-z.
    std::snprintf(line, sizeof line, "%.12f 0 %.12f %.12f 0 1 0 0 %.12f 0 %.12f %.12f\n", c, s, 333.0 * (1 - c), -s, c,
                  333.0 * s);
    gt << line;
    std::snprintf(line, sizeof line, "%.12f 0 %.12f %.12f 0 1 0 0 %.12f 0 %.12f %.12f\n", c, s, 336.33 * (1 - c), -s, c,
                  336.33 * s);
    est << line;
  }
  gt.close(), est.close();
  const fs::path out = Root() / "kitti";
  ASSERT_EQ(Navcal("evaluate --truth " + (Root() / "gt.txt").string() + " --estimate " + (Root() / "est.txt").string() +
                   " --segments kitti --out " + out.string()),
            0);
  const auto j = Json(out / "report.json");
  EXPECT_EQ(j["segments_summary"]["definition"], "kitti");
  EXPECT_EQ(j["plane"]["fitted"], true);
  EXPECT_NEAR(j["plane"]["normal"][1].get<double>(), -1.0, 1e-9);  // KITTI's ground: x-z, up is -y
  EXPECT_EQ(j["sync"]["time_offset_s"], 0.0);                      // frame k at k x 0.1 s on both
  // Scaled 1% on a circle: the error of a segment is 1% of its chord, which is shorter than its
  // arc (100 m: 0.996 of it, 200 m: 0.985), and no rotation at all.
  EXPECT_GT(j["segments_summary"]["translation_pct"].get<double>(), 0.98);
  EXPECT_LT(j["segments_summary"]["translation_pct"].get<double>(), 1.01);
  EXPECT_LT(j["segments_summary"]["rotation_deg_per_m"].get<double>(), 1e-6);

  std::ofstream helix(Root() / "helix.tum");
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.1 * k;
    std::snprintf(line, sizeof line, "%.3f %.9f %.9f %.9f 0 0 0 1\n", t, std::cos(0.5 * t), std::sin(0.5 * t),
                  0.02 * t);
    helix << line;
  }
  helix.close();
  const std::string h = (Root() / "helix.tum").string();
  EXPECT_EQ(Navcal("evaluate --truth " + h + " --estimate " + h + " --out " + (Root() / "helix").string()), 2);
  EXPECT_FALSE(fs::exists(Root() / "helix" / "report.json"));
  EXPECT_EQ(Navcal("evaluate --truth " + h + " --estimate " + h + " --allow-3d --out " + (Root() / "helix3d").string()),
            0);
  EXPECT_NE(Json(Root() / "helix3d" / "report.json")["plane"]["note"].get<std::string>().find("--allow-3d"),
            std::string::npos);
}

TEST(MapCommand, MapsWithTheRunsCalibrationAndWritesNoNan) {
  ASSERT_TRUE(Quick().ok) << test::ReadText(Quick().log);
  std::ofstream(Root() / "pixels.csv") << "id,px,py\nA,320,240\nB,100,400\n";
  const fs::path mapped = Root() / "mapped.csv";
  ASSERT_EQ(Navcal("map --calib " + (Quick().dir / "calib.yaml").string() + " --points " +
                   (Root() / "pixels.csv").string() + " --out " + mapped.string()),
            0);
  const std::string text = test::ReadText(mapped);
  EXPECT_EQ(text.rfind("id,px,py,x_mm,y_mm,extrapolated,se_x_mm,se_y_mm\n", 0), 0U) << text;
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;
  // A hand-written file without a covariance has no standard errors: empty fields, not nan.
  std::ofstream(Root() / "hand.yaml")
      << "navcal_calibration: 1\nmodel: poly\norder: 1\ncreated_utc: 2026-01-01T00:00:00Z\nsource: hand\n"
         "image_size_px: [640, 480]\nnormalization: {cx_px: 320, cy_px: 240, scale_px: 320}\n"
         "polynomial:\n  terms: [1, u, v]\n  x_mm: [1000, 500, 0]\n  y_mm: [800, 0, 500]\n"
         "uncertainty:\n  sigma_mm: 1.5\n  unscaled_covariance: []\nhull_px: [[0, 0], [640, 0], [640, 480], [0, 480]]\n"
         "statistics: {points: 4, inliers: 4, outliers: [], fit_rms_mm: 1, loo_rms_mm: 2, condition_number: 3}\n";
  ASSERT_EQ(Navcal("map --calib " + (Root() / "hand.yaml").string() + " --points " + (Root() / "pixels.csv").string() +
                   " --out " + mapped.string()),
            0);
  EXPECT_EQ(test::ReadText(mapped),
            "id,px,py,x_mm,y_mm,extrapolated,se_x_mm,se_y_mm\nA,320,240,1000,800,0,,\n"
            "B,100,400,656.25,1050,0,,\n");
}

}  // namespace
}  // namespace navcal::tools
