#include "service/table.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>

namespace wbe::service {
namespace {

TEST(TextTableTest, AlignsColumnsAndTrimsTrailingBlanks) {
  TextTable table({{"idx", TextTable::Align::kRight}, {"name"}, {"note"}});
  table.AddRow({"0", "l_elbow", ""});
  table.AddRow({"12", "x", "long note"});
  std::ostringstream out;
  table.Print(out, "> ");
  EXPECT_EQ(out.str(),
            "> idx  name     note\n"
            ">   0  l_elbow\n"
            ">  12  x        long note\n");
}

TEST(TextTableTest, RowWithWrongCellCountThrows) {
  TextTable table({{"a"}, {"b"}});
  EXPECT_THROW(table.AddRow({"only one"}), std::logic_error);
}

TEST(TextTableTest, FormatFixedRoundsAndDropsNegativeZero) {
  EXPECT_EQ(FormatFixed(0.785398, 4), "0.7854");
  EXPECT_EQ(FormatFixed(-1.5, 1), "-1.5");
  EXPECT_EQ(FormatFixed(-0.00001, 3), "0.000");
  EXPECT_EQ(FormatFixed(33.0599, 2), "33.06");
}

TEST(TextTableTest, JoinFirstCountsWhatItLeavesOut) {
  EXPECT_EQ(JoinFirst({}, 3), "");
  EXPECT_EQ(JoinFirst({"a", "b"}, 3), "a, b");
  EXPECT_EQ(JoinFirst({"a", "b", "c", "d", "e"}, 2), "a, b, ... (+3 more)");
}

}  // namespace
}  // namespace wbe::service
