#include "core/base/csv.hpp"

#include <gtest/gtest.h>

#include "core/base/error.hpp"

namespace navcal::core {
namespace {

TEST(CsvTable, AcceptsBomCrlfAndSpaces) {
  const auto t = CsvTable::Parse("\xEF\xBB\xBFpx , py\r\n 1.5 , 2\r\n\r\n3,4\r\n", "t.csv");
  ASSERT_EQ(t.header().size(), 2u);
  EXPECT_EQ(t.header()[0], "px");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_DOUBLE_EQ(t.Number(0, t.RequireColumn("px")), 1.5);
  EXPECT_EQ(t.LineOf(1), 4u);  // the blank line is skipped but counted
}

TEST(CsvTable, RejectsNonNumbersWithFileAndLine) {
  const auto t = CsvTable::Parse("a\nnan\nabc\ninf\n", "f.csv");
  for (std::size_t row = 0; row < 3; ++row) {
    try {
      t.Number(row, 0);
      FAIL() << "row " << row << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("f.csv:" + std::to_string(row + 2)), std::string::npos) << e.what();
    }
  }
}

TEST(CsvTable, RejectsEmptyRaggedAndBinary) {
  EXPECT_THROW(CsvTable::Parse("", "e.csv"), InputError);
  EXPECT_THROW(CsvTable::Parse("a,b\n1\n", "r.csv"), InputError);
  EXPECT_THROW(CsvTable::Parse(std::string("a\n\0\x01", 4), "b.csv"), InputError);
  EXPECT_THROW(CsvTable::Parse("a\n1\n", "m.csv").RequireColumn("b"), InputError);
}

TEST(CsvTable, QuotedFieldsRoundTrip) {
  const auto t = CsvTable::Parse("name,v\n" + CsvEscape("a,\"b\"") + ",1\n", "q.csv");
  EXPECT_EQ(t.Field(0, 0), "a,\"b\"");
}

TEST(CsvTable, NumbersBeyondTheirRangeNameLineAndColumn) {
  const auto t = CsvTable::Parse("x_mm,frame\n1e308,2.5\n-5,3\n", "r.csv");
  try {
    t.Number(0, 0, -1e6, 1e6);
    FAIL() << "1e308 was accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "r.csv:2: column 'x_mm': 1e308 is out of range [-1000000, 1000000]");
  }
  EXPECT_EQ(t.Number(1, 0, -1e6, 1e6), -5.0);
  EXPECT_THROW(t.Integer(0, 1, 0, 100), InputError);  // 2.5 is not a frame index
  EXPECT_EQ(t.Integer(1, 1, 0, 100), 3);
  EXPECT_THROW(t.Integer(1, 1, 4, 100), InputError);
}

TEST(CsvTable, DropsALastLineWithoutItsEndOnlyWhenAsked) {
  // What a kill leaves: "3,4" without its line end is a cut row in a recording, a row elsewhere.
  EXPECT_EQ(CsvTable::Parse("a,b\n1,2\n3,4", "k.csv", CsvTail::kDropUnended).rows(), 1u);
  EXPECT_EQ(CsvTable::Parse("a,b\n1,2\n3,4", "k.csv").rows(), 2u);
  EXPECT_EQ(CsvTable::Parse("\xEF\xBB\xBF"
                            "a,b\r\n1,2\r\n3,",
                            "k.csv", CsvTail::kDropUnended)
                .rows(),
            1u);
  EXPECT_THROW(CsvTable::Parse("a,b", "k.csv", CsvTail::kDropUnended), InputError);  // not even a header
}

TEST(CsvTable, OneBomPolicy) {
  EXPECT_EQ(StripBom("\xEF\xBB\xBFpx"), "px");
  EXPECT_EQ(StripBom("px"), "px");
  EXPECT_EQ(StripBom("\xEF\xBB"), "\xEF\xBB");  // a cut mark is not a mark
}

TEST(InputError, EscapesBytesATerminalWouldActOn) {
  // A binary field echoed in a message: control bytes, DEL and broken UTF-8 come out as \xHH;
  // valid UTF-8 (a file name in Cyrillic) passes; wrapping a message again changes nothing.
  const InputError e(std::string("f.csv:2: '\x1b[2J\x07\x7f\xff\n") + "\xD0\xBF\xD1\x83\xD1\x82\xD1\x8C'");
  EXPECT_STREQ(e.what(), "f.csv:2: '\\x1B[2J\\x07\\x7F\\xFF\\x0A\xD0\xBF\xD1\x83\xD1\x82\xD1\x8C'");
  EXPECT_EQ(InputError(std::string("dir: ") + e.what()).what(), std::string("dir: ") + e.what());
  EXPECT_EQ(PrintableText("\xE2\x82"), "\\xE2\\x82");  // a UTF-8 sequence cut short
}

}  // namespace
}  // namespace navcal::core
