// The command socket's framing: lines cut the same way whatever the reads, the length bound
// reported once and early, and the last line without its '\n'.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "daemon/command/LineAssembler.hpp"

namespace qrecover::daemon {
namespace {

// Every line next() gives, as "text" or "!text" when too long.
std::vector<std::string> drain(LineAssembler& lines) {
  std::vector<std::string> out;
  while (const std::optional<Line> line = lines.next()) {
    out.push_back((line->too_long ? "!" : "") + std::string(line->text));
  }
  return out;
}

TEST(LineAssembler, JoinsALineAcrossReads) {
  LineAssembler lines;
  lines.append("sta");
  EXPECT_TRUE(drain(lines).empty());
  lines.append("tus\narm\nki");
  EXPECT_EQ(drain(lines), (std::vector<std::string>{"status", "arm"}));
  EXPECT_EQ(lines.buffered(), 2U);
  lines.append("ll\n");
  EXPECT_EQ(drain(lines), (std::vector<std::string>{"kill"}));
  EXPECT_EQ(lines.buffered(), 0U);
}

TEST(LineAssembler, ReportsAnOverlongLineOnceBeforeItsEnd) {
  LineAssembler lines(4);
  lines.append("abcd");
  EXPECT_TRUE(drain(lines).empty()) << "at the bound, not over it";
  lines.append("ef");
  EXPECT_EQ(drain(lines), (std::vector<std::string>{"!abcde"}));
  EXPECT_EQ(lines.buffered(), 0U) << "the tail is dropped, not kept";
  lines.append("ghij");
  EXPECT_TRUE(drain(lines).empty());
  lines.append("k\narm\n");
  EXPECT_EQ(drain(lines), (std::vector<std::string>{"arm"}));
}

TEST(LineAssembler, ReportsACompleteOverlongLine) {
  LineAssembler lines(4);
  lines.append("abcdefgh\n\nok\n");
  EXPECT_EQ(drain(lines), (std::vector<std::string>{"!abcde", "", "ok"}));
}

TEST(LineAssembler, FinishGivesTheLastLineWithoutItsNewlineOnce) {
  LineAssembler lines;
  lines.append("status\narm");
  EXPECT_EQ(drain(lines), (std::vector<std::string>{"status"}));
  const std::optional<Line> last = lines.finish();
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->text, "arm");
  EXPECT_FALSE(lines.finish().has_value());
}

TEST(LineAssembler, FinishGivesNothingInsideADroppedLine) {
  LineAssembler lines(4);
  lines.append("abcdefgh");
  EXPECT_EQ(drain(lines), (std::vector<std::string>{"!abcde"}));
  EXPECT_FALSE(lines.finish().has_value());
}

}  // namespace
}  // namespace qrecover::daemon
