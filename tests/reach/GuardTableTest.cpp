// The guard table file: header fields, checksums, and the writer's validation.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "tools/reach/GuardTableFormat.hpp"
#include "tools/reach/GuardTableWriter.hpp"
#include "tools/reach/Problems.hpp"

namespace qrecover::reach {
namespace {

struct Table {
  ProblemSetup<float> setup = air3d<float>(11, 9, 10);
  Solution<float> solution;
  std::vector<std::byte> bytes;
  Table() {
    setup.problem.horizon_s = 0.2;
    solution = solve(setup.problem, setup.options);
    bytes = encodeGuardTable(*setup.grid, setup.problem, setup.options, solution,
                             {"air3d", "capture", {{"speed_m_s", 5.0}, {"turn_rad_s", 1.0}}});
  }
  GuardTableHeader header() const {
    GuardTableHeader h;
    std::memcpy(&h, bytes.data(), sizeof h);
    return h;
  }
};

TEST(GuardTableTest, HeaderDescribesGridProblemAndPayload) {
  const Table t;
  const GuardTableHeader h = t.header();
  EXPECT_EQ(std::memcmp(h.magic, kGuardTableMagic, 8), 0);
  EXPECT_EQ(h.version, kGuardTableVersion);
  EXPECT_EQ(h.headerBytes, sizeof(GuardTableHeader));
  EXPECT_EQ(h.dims, 3U);
  EXPECT_EQ(h.valueType, static_cast<std::uint32_t>(GuardValueType::kFloat32));
  EXPECT_EQ(h.setKind, static_cast<std::uint32_t>(GuardSetKind::kReachableTube));
  EXPECT_EQ(h.roles, kGuardControlMaximizes);  // avoid: control max, disturbance min
  EXPECT_EQ(h.nodes[0], 11U);
  EXPECT_EQ(h.nodes[2], 10U);
  EXPECT_EQ(h.nodes[3], 0U);
  EXPECT_EQ(h.periodicMask, 4U);
  EXPECT_DOUBLE_EQ(h.min[0], -6.0);
  EXPECT_DOUBLE_EQ(h.max[1], 10.0);
  EXPECT_DOUBLE_EQ(h.horizon_s, 0.2);
  EXPECT_DOUBLE_EQ(h.timeReached_s, 0.2);
  EXPECT_EQ(h.steps, t.solution.steps);
  EXPECT_STREQ(h.system, "air3d");
  EXPECT_EQ(h.parameterCount, 2U);
  EXPECT_STREQ(h.parameters[1].name, "turn_rad_s");
  EXPECT_DOUBLE_EQ(h.parameters[1].value, 1.0);
  EXPECT_EQ(h.payloadBytes, 11U * 9U * 10U * sizeof(float));
  EXPECT_EQ(t.bytes.size(), sizeof(GuardTableHeader) + h.payloadBytes);
  EXPECT_EQ(std::memcmp(t.bytes.data() + sizeof h, t.solution.value.data(), h.payloadBytes), 0);
}

TEST(GuardTableTest, ChecksumsCoverHeaderAndPayload) {
  Table t;
  const GuardTableHeader h = t.header();
  EXPECT_EQ(h.headerChecksum, guardHeaderChecksum(h));
  EXPECT_EQ(h.payloadChecksum, fnv1a64(t.bytes.data() + sizeof h, h.payloadBytes));
  // One flipped bit anywhere changes a checksum.
  t.bytes[sizeof h + 17] ^= std::byte{1};
  EXPECT_NE(h.payloadChecksum, fnv1a64(t.bytes.data() + sizeof h, h.payloadBytes));
  GuardTableHeader changed = h;
  changed.parameters[0].value = 5.5;
  EXPECT_NE(guardHeaderChecksum(changed), h.headerChecksum);
}

TEST(GuardTableTest, Fnv1aMatchesPublishedVectors) {
  EXPECT_EQ(fnv1a64("", 0), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a", 1), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar", 6), 0x85944171f73967e8ULL);
}

TEST(GuardTableTest, WriterRejectsLongNamesAndTooManyParameters) {
  Table t;
  const auto& s = t.setup;
  EXPECT_THROW(
      encodeGuardTable(*s.grid, s.problem, s.options, t.solution, {std::string(32, 'x'), "p", {}}),
      std::invalid_argument);
  GuardTableInfo many{"s", "p", {}};
  for (int i = 0; i < 33; ++i) {
    // Appended, not "k" + to_string: GCC 12 at -O3 warns falsely (-Wrestrict) on the latter.
    std::string name = std::to_string(i);
    name.insert(0, 1, 'k');
    many.parameters.emplace_back(name, 1.0);
  }
  EXPECT_THROW(encodeGuardTable(*s.grid, s.problem, s.options, t.solution, many),
               std::invalid_argument);
}

TEST(GuardTableTest, FileWriteIsExactAndAtomic) {
  const Table t;
  const auto path = std::filesystem::temp_directory_path() /
                    ("qrecover_guard_table_test_" + std::to_string(::getpid()) + ".bin");
  writeGuardTableFile(path, t.bytes);
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> back((std::istreambuf_iterator<char>(in)), {});
  ASSERT_EQ(back.size(), t.bytes.size());
  EXPECT_EQ(std::memcmp(back.data(), t.bytes.data(), back.size()), 0);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  std::filesystem::remove(path);
  EXPECT_THROW(writeGuardTableFile("/nonexistent-dir/x.bin", t.bytes), std::runtime_error);
}

}  // namespace
}  // namespace qrecover::reach
