// End to end: `navcal detect --images` on independent PNG frames from the tests' own generator
// (tests/core/marker_frames), with and without the tracker: every LED in its frame's rows, no
// false row, sub-pixel centres.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "tests/core/marker_frames.hpp"
#include "tests/tools/temp_root.hpp"

namespace navcal::tools {
namespace {

const std::string kNavcal = std::string(NAVCAL_BINARY_DIR) + "/tools/navcal";

// As in tests/core/marker_frames_test.cpp: a row within 1.5 px of the LED is that LED (centre
// errors are hundredths of a pixel, LEDs 3..6 px in radius); 0.05 px RMS is the target,
// which the frames' noise (sigma 1.5..3) and the 3-decimal CSV stay well inside.
constexpr double kSameLedPx = 1.5;
constexpr double kCentroidRmsPx = 0.05;

struct Row {
  double px = 0.0, py = 0.0;
  int marker = 0;
};

std::multimap<int, Row> ReadTrack(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("frame,t_s,marker,px,py,", 0), 0u) << line;
  std::multimap<int, Row> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (f.size() < 5) continue;
    rows.emplace(std::stoi(f[0]), Row{std::stod(f[3]), std::stod(f[4]), std::stoi(f[2])});
  }
  return rows;
}

class DetectImages : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(test::FreshProcessDir("navcal_detect_images"));
    truth_ = new std::vector<test::MarkerFrame>();
    test::MarkerFrames frames({}, 71);
    for (int i = 0; i < 120; ++i) {
      auto frame = frames.Next();
      char name[32];
      std::snprintf(name, sizeof name, "frame_%03d.png", i);
      ASSERT_TRUE(cv::imwrite((*dir_ / name).string(), frame.grey));
      frame.grey.release();
      truth_->push_back(frame);
    }
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete truth_;
  }

  int Detect(const std::string& extra, const std::string& out) {
    const std::string cmd = kNavcal + " detect --images '" + (*dir_ / "frame_*.png").string() + "' --out " +
                            (*dir_ / out).string() + " " + extra + " 2>" + (*dir_ / (out + ".err")).string();
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  void Check(const std::string& out) {
    const auto rows = ReadTrack(*dir_ / out);
    int leds = 0, found = 0, false_rows = 0;
    double sum_sq = 0.0;
    for (int i = 0; i < static_cast<int>(truth_->size()); ++i) {
      const auto& t = (*truth_)[static_cast<std::size_t>(i)];
      leds += t.led_px.has_value();
      const auto [begin, end] = rows.equal_range(i);
      bool seen = false;
      for (auto it = begin; it != end; ++it) {
        const double d = t.led_px ? std::hypot(it->second.px - t.led_px->x, it->second.py - t.led_px->y) : 1e9;
        if (d <= kSameLedPx && !seen) {
          seen = true;
          sum_sq += d * d;
        } else {
          ++false_rows;
          ADD_FAILURE() << out << ": false row in frame " << i << " at " << it->second.px << "," << it->second.py;
        }
      }
      found += seen;
      EXPECT_TRUE(seen || !t.led_px) << out << ": LED of frame " << i << " missing";
    }
    const double rms = std::sqrt(sum_sq / std::max(1, found));
    std::cout << out << ": found " << found << " of " << leds << ", false " << false_rows << ", RMS " << rms << " px\n";
    EXPECT_EQ(found, leds);
    EXPECT_LE(rms, kCentroidRmsPx);
  }

  static std::filesystem::path* dir_;
  static std::vector<test::MarkerFrame>* truth_;
};

std::filesystem::path* DetectImages::dir_ = nullptr;
std::vector<test::MarkerFrame>* DetectImages::truth_ = nullptr;

TEST_F(DetectImages, IndependentFramesByDefault) {
  ASSERT_EQ(Detect("", "images.csv"), 0);
  Check("images.csv");
  // One marker, searched whole in every frame: one id throughout.
  for (const auto& [frame, row] : ReadTrack(*dir_ / "images.csv")) EXPECT_EQ(row.marker, 1) << "frame " << frame;
}

TEST_F(DetectImages, WithTheTrackerOn) {
  ASSERT_EQ(Detect("--track", "tracked.csv"), 0);
  Check("tracked.csv");
}

TEST_F(DetectImages, NoMatchingFileIsExitTwo) {
  const std::string cmd = kNavcal + " detect --images '" + (*dir_ / "none_*.png").string() + "' --out " +
                          (*dir_ / "none.csv").string() + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "none.csv"));
}

}  // namespace
}  // namespace navcal::tools
