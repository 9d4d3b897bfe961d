// CsvTable, which the tests read recorded CSV through: the header, rows with its cells only,
// comment lines skipped wherever they stand.
#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/CsvTable.hpp"

namespace qrecover::testing {
namespace {

TEST(CsvTable, ReadsTheHeaderAndTheRowsOfAText) {
  const CsvTable table = CsvTable::fromText("time_ns,cycle\n10,1\n20,2\n");
  EXPECT_EQ(table.header(), (std::vector<std::string>{"time_ns", "cycle"}));
  ASSERT_EQ(table.rows(), 2U);
  EXPECT_EQ(table.integer(1, table.column("cycle")), 2);
  EXPECT_EQ(table.row(0), (std::vector<std::string>{"10", "1"}));
}

TEST(CsvTable, SkipsCommentLinesBeforeTheHeaderAndBetweenRows) {
  std::istringstream in(
      "# software_version: 0.1.0\n# config_hash: fnv1a64:0123\nseq,kind\n1,arming\n"
      "# gap: 5 cycles missing after cycle 1\n2,collision\n");
  const CsvTable table = CsvTable::read(in);
  EXPECT_EQ(table.header(), (std::vector<std::string>{"seq", "kind"}));
  ASSERT_EQ(table.rows(), 2U);
  EXPECT_EQ(table.text(1, table.column("kind")), "collision");
}

TEST(CsvTable, ALineWithOtherCellsThanTheHeaderIsNoRow) {
  const CsvTable table = CsvTable::fromText("a,b\n1,2\n1,2,3\n4\n");
  EXPECT_EQ(table.rows(), 1U);
  EXPECT_THROW((void)table.column("c"), std::out_of_range);
}

TEST(CsvTable, AnUnreadableFileIsAnEmptyTable) {
  const CsvTable table = CsvTable::read(std::string("/nonexistent/qrecover.csv"));
  EXPECT_TRUE(table.header().empty());
  EXPECT_EQ(table.rows(), 0U);
}

}  // namespace
}  // namespace qrecover::testing
