// Every number a user gives has a range of physical sense (core/base/input_limits.hpp,
// docs/reliability.md): beyond it the reader refuses the file with the line and the column,
// instead of passing a finite absurdity (1e308 mm) on to a fit or a report.
#include <string>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "core/calibration/reference_table.hpp"
#include "core/io/recording.hpp"
#include "core/io/track_csv.hpp"
#include "core/trajectory/tum_format.hpp"

namespace navcal::core {
namespace {

std::string MessageOf(const auto& parse) {
  try {
    parse();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(InputRanges, ReferenceTableRefusesAFarPoint) {
  const std::string head = "px,py,x_mm,y_mm\n10,20,330,472\n600,25,1915,472\n";
  EXPECT_EQ(MessageOf([&] { ParseReferenceTable(head + "12,460,1e308,1259\n", "t.csv"); }),
            "t.csv:4: column 'x_mm': 1e308 is out of range [-1000000, 1000000]");
  EXPECT_EQ(MessageOf([&] { ParseReferenceTable(head + "-2e5,460,330,1259\n", "t.csv"); }),
            "t.csv:4: column 'px': -2e5 is out of range [-100000, 100000]");
  EXPECT_EQ(ParseReferenceTable(head + "12,460,-999999,1259\n", "t.csv").size(), 3u);
}

TEST(InputRanges, TrackFileRefusesImpossibleRows) {
  const std::string head = "frame,t_s,marker,px,py,width_px,height_px,area_px\n";
  EXPECT_EQ(ParseTrackCsv(head + "0,1.5,1,320,240,5,5,21\n", "k.csv").size(), 1u);
  EXPECT_EQ(MessageOf([&] { ParseTrackCsv(head + "-1,1.5,1,320,240,5,5,21\n", "k.csv"); }),
            "k.csv:2: column 'frame': -1 is out of range [0, 1e+12]");
  EXPECT_EQ(MessageOf([&] { ParseTrackCsv(head + "0,1.5,1,320,240,5,5,1e10\n", "k.csv"); }),
            "k.csv:2: column 'area_px': 1e10 is out of range [0, 2147483647]");
  EXPECT_EQ(MessageOf([&] { ParseTrackCsv(head + "0,-9.2e18,1,320,240,5,5,21\n", "k.csv"); }),
            "k.csv:2: column 't_s': -9.2e18 is out of range [-1e+10, 1e+10]");
  EXPECT_EQ(MessageOf([&] { ParseTrackCsv(head + "0,1.5,1.5,320,240,5,5,21\n", "k.csv"); }),
            "k.csv:2: column 'marker': 1.5 is not a whole number");
}

TEST(InputRanges, FramesCsvOldAndNew) {
  // A recording from before the checksum column reads as before; a new one carries the CRC.
  const auto old_rows = ParseFramesCsv("frame,t_s,exposure_s\n0,100.02,0.004\n1,100.06,0.004\n", "frames.csv");
  ASSERT_EQ(old_rows.size(), 2u);
  EXPECT_FALSE(old_rows[1].pixels_crc32.has_value());
  const auto new_rows = ParseFramesCsv("frame,t_s,exposure_s,pixels_crc32\n0,100.02,0.004,cbf43926\n1,100.0", "f");
  ASSERT_EQ(new_rows.size(), 1u);  // the cut last line is dropped
  EXPECT_EQ(new_rows[0].pixels_crc32, 0xCBF43926u);
  EXPECT_EQ(MessageOf([] { ParseFramesCsv("frame,t_s,exposure_s,pixels_crc32\n0,1,0,xyz\n", "f.csv"); }),
            "f.csv:2: column 'pixels_crc32': 'xyz' is not 8 hex digits");
  EXPECT_EQ(MessageOf([] { ParseFramesCsv("frame,t_s,exposure_s\n0,1,-0.5\n", "f.csv"); }),
            "f.csv:2: column 'exposure_s': -0.5 is out of range [0, 3600]");
  // One BOM policy: a byte-order mark is skipped here as in every CSV reader.
  EXPECT_EQ(ParseFramesCsv("\xEF\xBB\xBF"
                           "frame,t_s,exposure_s\n0,1,0\n",
                           "f.csv")
                .size(),
            1u);
}

TEST(InputRanges, TumTrajectoryRefusesAFarCoordinate) {
  // The file: x = -9.2e18 m gave a 1.7e19 m distance beside a plausible drift.
  const std::string good = "0 0 0 0 0 0 0 1\n1 0.1 0 0 0 0 0 1\n";
  EXPECT_EQ(ParseTum(good, "a.tum").size(), 2u);
  const std::string far = MessageOf([&] { ParseTum(good + "2 -9.2e18 0 0 0 0 0 1\n", "a.tum"); });
  EXPECT_EQ(far.rfind("a.tum:3: ", 0), 0u) << far;
  EXPECT_NE(far.find("out of range"), std::string::npos) << far;
  // Quaternion components whose squares overflow (1e200): still a rotation, normalised without
  // overflow. A plain norm() gave inf and turned the orientation into four zeros.
  const PoseTrack huge = ParseTum(good + "2 0.2 0 0 1e200 1e200 0 1\n", "a.tum");
  ASSERT_EQ(huge.size(), 3u);
  EXPECT_NEAR(huge.poses[2].orientation.norm(), 1.0, 1e-12);
}

}  // namespace
}  // namespace navcal::core
