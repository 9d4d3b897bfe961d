#include "records/CycleFieldsDoc.hpp"

#include <sstream>
#include <utility>

#include "records/CycleFields.hpp"

namespace qrecover::daemon::fields {
namespace {

// "float[4]": a member's type as the table writes it.
std::string typeText(const IdlMember& m) {
  return "`" + m.type + (m.count > 0 ? "[" + std::to_string(m.count) + "]" : "") + "`";
}

// "q{w,x,y,z}_f", "cmd{1..4}", "raw{0..15}_": a row's CSV columns as the table writes them.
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

// Visits the table (forEachCycleField) and writes its rows.
struct Rows {
  std::string text;

  template <class T>
  void field(T CycleRecord::* /*member*/, const FieldSpec& spec) {
    const std::string columns =
        columnsText(spec.csv_prefix, spec.labels, countOf<T>(), spec.csv_suffix);
    if (spec.dds_index >= 0) {
      text += row(columns, std::string("`") + spec.dds_name + "`",
                  typeText(idlMember<T>(spec.dds_name)), spec.unit, spec.csv, spec.compare);
    } else {
      text += row(columns, std::string("(exact twin of `") + spec.dds_name + "`)", "", spec.unit,
                  spec.csv, spec.compare);
    }
  }

  template <class A, class Sub>
  void nested(A CycleRecord::* /*member*/, const NestedSpec& spec, Sub sub) {
    using Element = typename A::value_type;
    const std::string prefix = columnsText(spec.csv_prefix, spec.labels, A{}.size(), "") + "_";
    sub([&](auto element_member, const SubFieldSpec& sub_row) {
      using T = std::remove_cvref_t<decltype(std::declval<Element&>().*element_member)>;
      text +=
          row(columnsText(prefix + sub_row.csv_name, sub_row.labels, countOf<T>(), ""),
              std::string("`") + spec.dds_name + "[]." + sub_row.dds_name + "`",
              typeText(idlMember<T>(sub_row.dds_name)), sub_row.unit, sub_row.csv, kNotCompared);
    });
  }
};

}  // namespace

std::string cycleFieldsMarkdown() {
  Rows rows;
  forEachCycleField(rows);
  return "| CSV columns | `Cycle_` member | IDL type | unit | CSV format | replay compares |\n"
         "| --- | --- | --- | --- | --- | --- |\n" +
         rows.text;
}

}  // namespace qrecover::daemon::fields
