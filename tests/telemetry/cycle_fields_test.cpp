// The field table (records/CycleFields.hpp) against what is written outside C++: the IDL
// that idlc compiles (Cycle_ and its element structs: the members' names, order and types) and
// the field table of docs/TELEMETRY.md (generated from the table: a failure prints the text).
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

namespace qrecover::daemon::fields {
namespace {

struct IdlMember {
  std::string type;  ///< "float", "ImuRaw_", ...
  std::string name;
  std::size_t count = 0;  ///< 0: a value, else the array's length
  bool operator==(const IdlMember&) const = default;
};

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

template <class T>
std::string idlType() {
  if constexpr (std::is_enum_v<T>) {
    static_assert(std::is_same_v<std::underlying_type_t<T>, std::uint8_t>);
    return "uint8";
  } else if constexpr (std::is_same_v<T, bool>) {
    return "boolean";
  } else if constexpr (std::is_same_v<T, float>) {
    return "float";
  } else if constexpr (std::is_same_v<T, std::int16_t>) {
    return "int16";
  } else if constexpr (std::is_same_v<T, std::uint8_t>) {
    return "uint8";
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return "int32";
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    return "uint32";
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    return "int64";
  } else {
    static_assert(std::is_same_v<T, std::uint64_t>, "a type the IDL mapping does not know");
    return "uint64";
  }
}

template <class T>
IdlMember idlMember(const char* name) {
  if constexpr (requires(T t) { t.size(); }) {
    return {idlType<typename T::value_type>(), name, T{}.size()};
  } else {
    return {idlType<T>(), name, 0};
  }
}

// "float[4]": a member's type as the docs write it.
std::string typeText(const IdlMember& m) {
  return "`" + m.type + (m.count > 0 ? "[" + std::to_string(m.count) + "]" : "") + "`";
}

// "q{w,x,y,z}_f", "cmd{1..4}", "raw{0..15}_": a row's CSV columns as the docs write them.
std::string columnsText(const std::string& prefix, const char* labels, std::size_t count,
                        const std::string& suffix) {
  if (labels[0] == '\0') {
    return prefix + suffix;
  }
  if (labels[0] == '#') {
    return prefix + "{" + elementLabel(labels, 0) + ".." + elementLabel(labels, count - 1) + "}" +
           suffix;
  }
  std::string list;
  for (std::size_t i = 0; i < count; ++i) {
    list += (i == 0 ? "" : ",") + elementLabel(labels, i);
  }
  return prefix + "{" + list + "}" + suffix;
}

template <class T>
std::size_t countOf() {
  if constexpr (requires(T t) { t.size(); }) {
    return T{}.size();
  } else {
    return 1;
  }
}

std::string formatText(CsvFormat f) {
  switch (f.kind) {
    case CsvKind::kInteger:
      return "integer";
    case CsvKind::kName:
      return "name";
    case CsvKind::kFixed:
      return std::to_string(f.decimals) + " decimals";
    case CsvKind::kExact:
      return "9 digits";
  }
  return "?";
}

std::string compareText(Compare c) {
  if (!c.compared) {
    return "";
  }
  if (c.abs == 0.0 && c.rel == 0.0) {
    return "equal";
  }
  std::ostringstream text;
  text << c.abs << " + 1e-5 rel";
  return text.str();
}

std::string row(const std::string& columns, const std::string& member, const std::string& type,
                const char* unit, CsvFormat format, Compare compare) {
  return "| `" + columns + "` | " + member + " | " + type + " | " + unit + " | " +
         formatText(format) + " | " + compareText(compare) + " |\n";
}

// Visits the table for both checks: Cycle_'s members by dds_index, the element structs' members,
// and the docs' rows in CSV order.
struct Collector {
  std::vector<std::pair<int, IdlMember>> cycle;
  std::vector<std::pair<std::string, std::vector<IdlMember>>> elements;
  std::string docs;

  template <class T>
  void field(T CycleRecord::* /*member*/, const FieldSpec& spec) {
    const std::string columns =
        columnsText(spec.csv_prefix, spec.labels, countOf<T>(), spec.csv_suffix);
    if (spec.dds_index >= 0) {
      cycle.emplace_back(spec.dds_index, idlMember<T>(spec.dds_name));
      docs += row(columns, std::string("`") + spec.dds_name + "`",
                  typeText(idlMember<T>(spec.dds_name)), spec.unit, spec.csv, spec.compare);
    } else {
      docs += row(columns, std::string("(exact twin of `") + spec.dds_name + "`)", "", spec.unit,
                  spec.csv, spec.compare);
    }
  }

  template <class A, class Sub>
  void nested(A CycleRecord::* /*member*/, const NestedSpec& spec, Sub sub) {
    using Element = typename A::value_type;
    cycle.emplace_back(spec.dds_index, IdlMember{spec.dds_type, spec.dds_name, A{}.size()});
    auto& members = elements.emplace_back(spec.dds_type, std::vector<IdlMember>{}).second;
    const std::string prefix = columnsText(spec.csv_prefix, spec.labels, A{}.size(), "") + "_";
    sub([&](auto element_member, const SubFieldSpec& sub_row) {
      using T = std::remove_cvref_t<decltype(std::declval<Element&>().*element_member)>;
      members.push_back(idlMember<T>(sub_row.dds_name));
      docs += row(columnsText(prefix + sub_row.csv_name, sub_row.labels, countOf<T>(), ""),
                  std::string("`") + spec.dds_name + "[]." + sub_row.dds_name + "`",
                  typeText(members.back()), sub_row.unit, sub_row.csv, kNotCompared);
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

TEST(CycleFields, TheDocsTableIsTheTable) {
  const std::string begin = "<!-- the cycle's fields: tests/telemetry/cycle_fields_test.cpp -->\n";
  const std::string end = "<!-- end of the cycle's fields -->";
  const std::string header =
      "| CSV columns | `Cycle_` member | IDL type | unit | CSV format | replay compares |\n"
      "| --- | --- | --- | --- | --- | --- |\n";
  const std::string docs = readFile(kDocsPath);
  const std::size_t from = docs.find(begin);
  const std::size_t to = docs.find(end);
  ASSERT_NE(from, std::string::npos) << kDocsPath << " has no line " << begin;
  ASSERT_NE(to, std::string::npos) << kDocsPath << " has no line " << end;
  const std::string expected = header + collected().docs;
  EXPECT_EQ(docs.substr(from + begin.size(), to - from - begin.size()), expected)
      << "docs/TELEMETRY.md, between the markers, should read:\n"
      << expected;
}

}  // namespace
}  // namespace qrecover::daemon::fields
