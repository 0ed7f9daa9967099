#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "core/trajectory/csv_format.hpp"
#include "core/trajectory/kitti_format.hpp"
#include "core/trajectory/trajectory_file.hpp"
#include "core/trajectory/tum_format.hpp"
#include "tests/tools/temp_root.hpp"

namespace navcal::core {
namespace {

std::string Temp(const std::string& name, const std::string& text) {
  static const auto dir = test::FreshProcessDir("navcal_trajectory_files_test");
  const auto path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string ErrorOf(const std::string& path, const TrajectoryReadConfig& config = {}) {
  try {
    ReadPoseTrack(path, config);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(TrajectoryFiles, FormatIsToldByContentWhateverTheName) {
  const std::string tum = "# t x y z qx qy qz qw\n1 0 0 0 0 0 0 1\n2 1 0 0 0 0 0 1\n";
  const std::string kitti = "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 2\n";
  const std::string csv = "t_s,x_mm,y_mm,theta_rad\n0,0,0,0.5\n1,1000,0,0.5\n";
  EXPECT_EQ(ReadPoseTrack(Temp("a.dat", tum)).format, "tum");
  EXPECT_EQ(ReadPoseTrack(Temp("b.txt", kitti)).format, "kitti");
  EXPECT_EQ(ReadPoseTrack(Temp("c.txt", csv)).format, "csv");
  // Forcing a format that does not fit fails on the first line, naming it.
  TrajectoryReadConfig forced;
  forced.format = TrajectoryFormat::kTum;
  EXPECT_NE(ErrorOf(Temp("d.txt", kitti), forced).find("d.txt:1: expected 8 fields"), std::string::npos);
  EXPECT_NE(ErrorOf(Temp("e.txt", "1 2 3\n")).find("e.txt:1: 3 fields"), std::string::npos);
}

TEST(TrajectoryFiles, DuplicateStampsAreDroppedCountedAndTheFirstKept) {
  // fr2_desk style: one line repeated exactly, one stamp repeated with another pose.
  const std::string tum =
      "0.0 0 0 0 0 0 0 1\n"
      "0.1 1 0 0 0 0 0 1\n"
      "0.1 1 0 0 0 0 0 1\n"
      "0.2 2 0 0 0 0 0 1\n"
      "0.2 9 9 9 0 0 0 1\n"
      "0.3 3 0 0 0 0 0 1\n";
  const PoseTrack t = ReadPoseTrack(Temp("dup.tum", tum));
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t.duplicates_dropped, 2u);
  EXPECT_DOUBLE_EQ(t.poses[2].position_m.x(), 2.0);
  EXPECT_NE(t.note.find("dup.tum:3"), std::string::npos) << t.note;
  EXPECT_NE(t.note.find("1 with a different pose"), std::string::npos) << t.note;
  // Going backwards stays an error naming the line.
  EXPECT_NE(ErrorOf(Temp("back.tum", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n")).find("back.tum:3"),
            std::string::npos);
}

TEST(TrajectoryFiles, KittiPosesTakeTimesOrTenHertz) {
  // A quarter turn about the camera's y axis and a translation: R = Ry(90 deg).
  const std::string kitti =
      "1 0 0 0 0 1 0 0 0 0 1 0\n"
      "0 0 1 1.5 0 1 0 -0.2 -1 0 0 3\n"
      "0 0 1 2.5 0 1 0 -0.2 -1 0 0 4\n";
  const PoseTrack ten_hz = ReadPoseTrack(Temp("k.txt", kitti));
  EXPECT_DOUBLE_EQ(ten_hz.poses[2].t_s, 0.2);
  EXPECT_NE(ten_hz.note.find("frame k at k x 0.1 s"), std::string::npos);
  EXPECT_EQ(ten_hz.poses[1].position_m, Eigen::Vector3d(1.5, -0.2, 3.0));
  const Eigen::Vector3d x_axis = ten_hz.poses[1].orientation * Eigen::Vector3d::UnitX();
  EXPECT_NEAR((x_axis - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-15);
  TrajectoryReadConfig times;
  times.times_path = Temp("times.txt", "0.000000e+00\n1.036000e-01\n2.072000e-01\n");
  EXPECT_DOUBLE_EQ(ReadPoseTrack(Temp("k2.txt", kitti), times).poses[2].t_s, 0.2072);
  times.times_path = Temp("short.txt", "0\n0.1\n");
  EXPECT_NE(ErrorOf(Temp("k3.txt", kitti), times).find("more poses than times"), std::string::npos);
  EXPECT_NE(ErrorOf(Temp("k4.txt", "2 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0\n")).find("k4.txt:1: the 3 x 3"),
            std::string::npos);
  // The writer's text reads back to the same poses (9 significant digits).
  const PoseTrack back = ParseKitti(FormatKitti(ten_hz), "back");
  EXPECT_NEAR((back.poses[2].position_m - ten_hz.poses[2].position_m).norm(), 0.0, 1e-8);
}

TEST(TrajectoryFiles, HeadingAbsentIsWrittenAndReadAsAbsent) {
  PoseTrack track;
  track.has_orientation = false;
  for (int k = 0; k < 3; ++k) track.poses.push_back(PlanarPose(k * 0.04, 0.01 * k, 0.02, 0.0));
  const std::string csv = FormatCsvTrajectory(track);
  EXPECT_NE(csv.find("0.040000000,10.000000,20.000000,\n"), std::string::npos) << csv;
  EXPECT_FALSE(ParseCsvTrajectory(csv, "c.csv").has_orientation);
  const std::string tum = FormatTum(track);
  EXPECT_NE(tum.find(kTumNoHeadingComment), std::string::npos);
  EXPECT_FALSE(ParseTum(tum, "c.tum").has_orientation);
  // A heading that is really 0 is kept: only the marker (or identity everywhere) means absent.
  PoseTrack zero = track;
  zero.has_orientation = true;
  zero.poses[1] = PlanarPose(0.04, 0.01, 0.02, 0.3);
  EXPECT_TRUE(ParseTum(FormatTum(zero), "z.tum").has_orientation);
  EXPECT_TRUE(ParseCsvTrajectory(FormatCsvTrajectory(zero), "z.csv").has_orientation);
  // Half-empty heading columns are refused with the line.
  EXPECT_NE(ErrorOf(Temp("half.csv", "t_s,x_mm,y_mm,theta_rad\n0,0,0,0.1\n1,1,1,\n")).find("half.csv:3"),
            std::string::npos);
}

TEST(TrajectoryFiles, BadInputNamesFileAndLine) {
  EXPECT_NE(ErrorOf(Temp("bad1.tum", "# c\n0 0 0 0 0 0 0 1\n1 0 0 0 0 0\n")).find("bad1.tum:3"), std::string::npos);
  EXPECT_NE(ErrorOf(Temp("bad2.tum", "0 0 0 0 0 0 0 1\n1 x 0 0 0 0 0 1\n")).find("bad2.tum:2"), std::string::npos);
  EXPECT_NE(ErrorOf(Temp("bad3.tum", "0 0 0 0 0 0 0 1\n1 nan 0 0 0 0 0 1\n")).find("bad3.tum:2"), std::string::npos);
  EXPECT_NE(ErrorOf(Temp("bad4.csv", "t_s,x_mm\n0,1\n1,2\n")).find("missing column 'y_mm'"), std::string::npos);
  EXPECT_NE(ErrorOf(Temp("bad5.csv", "t_s,x_mm,y_mm\n0,1,2\n1,abc,2\n")).find("bad5.csv:3"), std::string::npos);
  EXPECT_NE(ErrorOf(Temp("bad6.csv", "t_s,x_mm,y_mm\n0,1,2\n")).find("at least 2"), std::string::npos);
  EXPECT_NE(ErrorOf(Temp("bad7.tum", "0 0 0 0 0 0 0 0\n1 0 0 0 0 0 0 0\n")).find("bad7.tum:1: zero quaternion"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Temp("bad8.tum", std::string("\0\1\2 binary", 10))).find("bad8.tum"), std::string::npos);
  EXPECT_NE(ErrorOf(Temp("empty.tum", "# nothing\n")).find("empty.tum: no trajectory data"), std::string::npos);
}

}  // namespace
}  // namespace navcal::core
