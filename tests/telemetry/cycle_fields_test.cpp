// The field table (records/CycleFields.hpp) against what is written outside C++: the IDL
// that idlc compiles (Cycle_ and its element structs: the members' names, order and types); and
// the readers' table generated from it (records/CycleFieldsDoc.hpp), which docs/TELEMETRY.md
// points to instead of keeping a copy.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "records/CycleFields.hpp"
#include "records/CycleFieldsDoc.hpp"

namespace qrecover::daemon::fields {
namespace {

std::ostream& operator<<(std::ostream& out, const IdlMember& m) {
  return out << m.type << " " << m.name << (m.count > 0 ? "[" + std::to_string(m.count) + "]" : "");
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The members of `struct name { ... };` in the IDL, in order, comments dropped.
std::vector<IdlMember> idlStruct(const std::string& idl, const std::string& name) {
  std::vector<IdlMember> members;
  std::istringstream lines(idl.substr(idl.find("struct " + name + " {")));
  std::string line;
  std::getline(lines, line);
  const std::regex member(R"(^\s*(\w+)\s+(\w+)(\[(\d+)\])?\s*;)");
  while (std::getline(lines, line) && line.find("};") == std::string::npos) {
    std::smatch m;
    const std::string code = line.substr(0, line.find("//"));
    if (std::regex_search(code, m, member)) {
      members.push_back(
          {m[1].str(), m[2].str(), m[4].matched ? std::stoul(m[4].str()) : std::size_t{0}});
    }
  }
  return members;
}

// "" when equal, else where the IDL's members first differ from the table's.
std::string firstDifference(const std::vector<IdlMember>& idl,
                            const std::vector<IdlMember>& table) {
  for (std::size_t i = 0; i < std::max(idl.size(), table.size()); ++i) {
    if (i >= idl.size() || i >= table.size() || !(idl[i] == table[i])) {
      std::ostringstream text;
      text << "member " << i << ": the IDL has ";
      if (i < idl.size()) {
        text << idl[i];
      } else {
        text << "nothing";
      }
      text << ", the table ";
      if (i < table.size()) {
        text << table[i];
      } else {
        text << "nothing";
      }
      return text.str();
    }
  }
  return {};
}

// Visits the table: Cycle_'s members by dds_index, and the element structs' members.
struct Collector {
  std::vector<std::pair<int, IdlMember>> cycle;
  std::vector<std::pair<std::string, std::vector<IdlMember>>> elements;
  std::vector<IdlMember> values;  ///< the members that are not element structs

  template <class T>
  void field(T CycleRecord::* /*member*/, const FieldSpec& spec) {
    if (spec.dds_index >= 0) {
      cycle.emplace_back(spec.dds_index, idlMember<T>(spec.dds_name));
      values.push_back(cycle.back().second);
    }
  }

  template <class A, class Sub>
  void nested(A CycleRecord::* /*member*/, const NestedSpec& spec, Sub sub) {
    using Element = typename A::value_type;
    cycle.emplace_back(spec.dds_index, IdlMember{spec.dds_type, spec.dds_name, A{}.size()});
    auto& members = elements.emplace_back(spec.dds_type, std::vector<IdlMember>{}).second;
    sub([&](auto element_member, const SubFieldSpec& sub_row) {
      using T = std::remove_cvref_t<decltype(std::declval<Element&>().*element_member)>;
      members.push_back(idlMember<T>(sub_row.dds_name));
    });
  }
};

Collector collected() {
  Collector c;
  forEachCycleField(c);
  std::sort(c.cycle.begin(), c.cycle.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  return c;
}

const std::string kIdlPath = QRECOVER_SOURCE_DIR "/telemetry/qrecover_msgs.idl";
const std::string kDocsPath = QRECOVER_SOURCE_DIR "/docs/TELEMETRY.md";

TEST(CycleFields, TheIdlsCycleHasTheTablesMembersInItsOrder) {
  const std::string idl = readFile(kIdlPath);
  std::vector<IdlMember> expected;
  for (const auto& [index, member] : collected().cycle) {
    expected.push_back(member);
  }
  EXPECT_EQ(firstDifference(idlStruct(idl, "Cycle_"), expected), "");
}

TEST(CycleFields, TheIdlsElementStructsHaveTheSubTablesMembers) {
  const std::string idl = readFile(kIdlPath);
  const Collector c = collected();
  ASSERT_EQ(c.elements.size(), 3U);
  for (const auto& [type, members] : c.elements) {
    EXPECT_EQ(firstDifference(idlStruct(idl, type), members), "") << type;
  }
}

TEST(CycleFields, TheReadersTableHasARowForEveryMember) {
  const std::string table = cycleFieldsMarkdown();
  const Collector c = collected();
  for (const IdlMember& member : c.values) {
    EXPECT_NE(table.find("| `" + member.name + "` | `" + member.type), std::string::npos)
        << member.name << " has no row";
  }
  for (const auto& [type, members] : c.elements) {
    for (const IdlMember& member : members) {
      EXPECT_NE(table.find("[]." + member.name + "` | `" + member.type), std::string::npos)
          << type << "." << member.name << " has no row";
    }
  }
}

TEST(CycleFields, TheDocsPointToTheGeneratedTableAndKeepNoCopy) {
  const std::string docs = readFile(kDocsPath);
  EXPECT_NE(docs.find("build/docs/cycle-fields.md"), std::string::npos);
  EXPECT_EQ(docs.find("| CSV columns | `Cycle_` member |"), std::string::npos)
      << kDocsPath << " holds a copy of the table that the next field would make stale";
}

}  // namespace
}  // namespace qrecover::daemon::fields
