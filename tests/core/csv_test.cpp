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

}  // namespace
}  // namespace navcal::core
