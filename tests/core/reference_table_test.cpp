// core::ReadReferenceTable on tables written the way people write them: a spreadsheet's export
// (columns in any order, an id column, CRLF line ends), and the ways such files go wrong.
#include "core/calibration/reference_table.hpp"

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/base/error.hpp"

namespace navcal::core {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("navcal_reference_table_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadReferenceTable(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

TEST(ReferenceTable, ColumnsInAnyOrderWithIdsAndCrlf) {
  const auto points = ReadReferenceTable(
      Write("export.csv", "id,x_mm,y_mm,px,py\r\nA1,330,472,101.25,88.5\r\nA2,647,472,190,88.75\r\n"));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].id, "A1");
  EXPECT_DOUBLE_EQ(points[0].pixel_in_image.x(), 101.25);
  EXPECT_DOUBLE_EQ(points[0].pixel_in_image.y(), 88.5);
  EXPECT_DOUBLE_EQ(points[0].point_in_floor_m.x(), 0.330);  // millimetres in the file, metres inside
  EXPECT_DOUBLE_EQ(points[1].point_in_floor_m.y(), 0.472);
}

TEST(ReferenceTable, WithoutAnIdColumnTheRowNumberIsTheId) {
  const auto points = ReadReferenceTable(Write("plain.csv", "px,py,x_mm,y_mm\n1,2,3,4\n5,6,7,8\n"));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].id, "1");
  EXPECT_EQ(points[1].id, "2");
}

TEST(ReferenceTable, BadTablesNameTheFileAndWhatIsWrong) {
  const std::string missing = (std::filesystem::temp_directory_path() / "navcal_no_such_table.csv").string();
  EXPECT_NE(ErrorOf(missing).find(missing), std::string::npos);
  const std::string no_column = Write("no_column.csv", "px,py,x_mm\n1,2,3\n");
  EXPECT_NE(ErrorOf(no_column).find("y_mm"), std::string::npos) << ErrorOf(no_column);
  const std::string empty = Write("empty.csv", "px,py,x_mm,y_mm\n");
  EXPECT_NE(ErrorOf(empty).find(empty), std::string::npos) << ErrorOf(empty);
  const std::string not_a_number = Write("nan.csv", "px,py,x_mm,y_mm\n1,2,3,4\n1,two,3,4\n");
  const std::string e = ErrorOf(not_a_number);
  EXPECT_NE(e.find(not_a_number), std::string::npos) << e;
  EXPECT_NE(e.find("3"), std::string::npos) << e;  // the file's line 3
  EXPECT_NE(ErrorOf(Write("inf.csv", "px,py,x_mm,y_mm\n1,2,inf,4\n")), "");
}

}  // namespace
}  // namespace navcal::core
