#include "records/CycleCsvRecorder.hpp"

#include <charconv>
#include <cinttypes>
#include <functional>
#include <type_traits>

#include "records/CycleFields.hpp"

namespace qrecover::daemon {
namespace {

// One column: its name, how a record's field becomes text and how text becomes the field again.
struct Column {
  std::string name;
  std::function<void(const CycleRecord&, std::string&)> write;
  std::function<bool(std::string_view, CycleRecord&)> read;
};

template <class T>
bool parseNumber(std::string_view text, T& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc{} && ptr == end;
}

// Integers (and int-coded enums), in decimal.
template <class F>
Column integer(std::string name, F field) {
  return {std::move(name),
          [field](const CycleRecord& r, std::string& out) {
            using T = std::remove_cvref_t<decltype(field(r))>;
            if constexpr (std::is_enum_v<T>) {
              out += std::to_string(static_cast<int>(field(r)));
            } else if constexpr (std::is_same_v<T, bool>) {
              out += field(r) ? '1' : '0';
            } else {
              out += std::to_string(field(r));
            }
          },
          [field](std::string_view text, CycleRecord& r) {
            using T = std::remove_cvref_t<decltype(field(r))>;
            if constexpr (std::is_enum_v<T>) {
              int value = 0;
              const bool ok = parseNumber(text, value) && value >= 0 && value <= 255;
              field(r) = static_cast<T>(value);
              return ok;
            } else if constexpr (std::is_same_v<T, bool>) {
              field(r) = text == "1";
              return text == "1" || text == "0";
            } else {
              return parseNumber(text, field(r));
            }
          }};
}

// A float printed with `precision` decimals (the original columns) or, with precision < 0, with
// nine significant digits: enough for every float to read back bit for bit.
template <class F>
Column real(std::string name, F field, int precision = -1) {
  return {std::move(name),
          [field, precision](const CycleRecord& r, std::string& out) {
            char text[48];
            const int n = precision < 0 ? std::snprintf(text, sizeof text, "%.9g",
                                                        static_cast<double>(field(r)))
                                        : std::snprintf(text, sizeof text, "%.*f", precision,
                                                        static_cast<double>(field(r)));
            out.append(text, n > 0 ? static_cast<std::size_t>(n) : 0U);
          },
          [field](std::string_view text, CycleRecord& r) { return parseNumber(text, field(r)); }};
}

// An enum by its name (toString), as the original columns print state, imu_status and mode.
template <class E, class F>
Column named(std::string name, F field, int count) {
  return {std::move(name),
          [field](const CycleRecord& r, std::string& out) {
            if constexpr (std::is_same_v<E, control::FlightMode>) {
              out += control::toString(field(r));
            } else {
              out += toString(field(r));
            }
          },
          [field, count](std::string_view text, CycleRecord& r) {
            for (int v = 0; v < count; ++v) {
              const auto value = static_cast<E>(v);
              const char* label = nullptr;
              if constexpr (std::is_same_v<E, control::FlightMode>) {
                label = control::toString(value);
              } else {
                label = toString(value);
              }
              if (text == label) {
                field(r) = value;
                return true;
              }
            }
            return false;
          }};
}

// The enumerations written by name, and how many names each has (0: by number only).
template <class E>
constexpr int enumCount() {
  if constexpr (std::is_same_v<E, VehicleState>) {
    return static_cast<int>(VehicleState::kKilled) + 1;
  } else if constexpr (std::is_same_v<E, ImuStatus>) {
    return static_cast<int>(ImuStatus::kLost) + 1;
  } else if constexpr (std::is_same_v<E, control::FlightMode>) {
    return static_cast<int>(control::FlightMode::kRecovery) + 1;
  } else {
    return 0;
  }
}

// The column of one value (reached through `field`) in the format the table gives it.
template <class T, class F>
Column columnOf(std::string name, F field, fields::CsvFormat format) {
  if constexpr (std::is_floating_point_v<T>) {
    return real(std::move(name), field,
                format.kind == fields::CsvKind::kFixed ? format.decimals : -1);
  } else if constexpr (std::is_enum_v<T>) {
    if constexpr (enumCount<T>() > 0) {
      if (format.kind == fields::CsvKind::kName) {
        return named<T>(std::move(name), field, enumCount<T>());
      }
    }
    return integer(std::move(name), field);
  } else {
    return integer(std::move(name), field);
  }
}

template <class T>
struct ArrayTraits {
  static constexpr std::size_t kSize = 0;  // a value, not an array
  using Element = T;
};
template <class T, std::size_t N>
struct ArrayTraits<std::array<T, N>> {
  static constexpr std::size_t kSize = N;
  using Element = T;
};

// The columns of a value or of each element of an array, `reach` giving the member in a record.
template <class T, class Reach>
void addColumns(std::vector<Column>& c, const std::string& name, const char* labels,
                const char* suffix, fields::CsvFormat format, Reach reach) {
  using Traits = ArrayTraits<T>;
  if constexpr (Traits::kSize == 0) {
    c.push_back(columnOf<T>(name + suffix, reach, format));
  } else {
    for (std::size_t i = 0; i < Traits::kSize; ++i) {
      c.push_back(columnOf<typename Traits::Element>(
          name + fields::elementLabel(labels, i) + suffix,
          [ reach, i ](auto& r) -> auto& { return reach(r)[i]; }, format));
    }
  }
}

// Builds the columns from the field table, in its order.
struct ColumnBuilder {
  std::vector<Column>& c;

  template <class T>
  void field(T CycleRecord::*member, const fields::FieldSpec& spec) {
    addColumns<T>(
        c, spec.csv_prefix, spec.labels, spec.csv_suffix,
        spec.csv, [member](auto& r) -> auto& { return r.*member; });
  }

  template <class A, class Sub>
  void nested(A CycleRecord::*member, const fields::NestedSpec& spec, Sub sub) {
    for (std::size_t k = 0; k < ArrayTraits<A>::kSize; ++k) {
      const std::string prefix = spec.csv_prefix + fields::elementLabel(spec.labels, k) + "_";
      sub([&](auto element_member, const fields::SubFieldSpec& row) {
        using T =
            std::remove_cvref_t<decltype(std::declval<typename A::value_type&>().*element_member)>;
        addColumns<T>(
            c, prefix + row.csv_name, row.labels, "", row.csv,
            [ member, k,
              element_member ](auto& r) -> auto& { return (r.*member)[k].*element_member; });
      });
    }
  }
};

std::vector<Column> makeColumns() {
  std::vector<Column> c;
  fields::forEachCycleField(ColumnBuilder{c});
  return c;
}

const std::vector<Column>& columns() {
  static const std::vector<Column> all = makeColumns();
  return all;
}

std::string headerOf() {
  std::string header;
  for (const Column& column : columns()) {
    header += header.empty() ? "" : ",";
    header += column.name;
  }
  return header;
}

std::vector<std::string_view> cellsOf(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(
        line.substr(start, comma == std::string_view::npos ? line.npos : comma - start));
    if (comma == std::string_view::npos) {
      return cells;
    }
    start = comma + 1;
  }
}

const std::string kHeader = headerOf();

}  // namespace

const char* const kCycleCsvHeader = kHeader.c_str();

const char* const kEventCsvHeader =
    "seq,time_ns,kind,reason,state_from,state_to,mode_from,mode_to,mode_cause,motor,request_id,"
    "value,peak_m_s2,delta_v_m_s";

std::string cycleCsvLine(const CycleRecord& r) {
  std::string line;
  line.reserve(2048);
  for (const Column& column : columns()) {
    if (!line.empty()) {
      line += ',';
    }
    column.write(r, line);
  }
  return line;
}

std::string eventCsvLine(const EventRecord& e, std::uint64_t seq) {
  char line[512];
  const int n = std::snprintf(
      line, sizeof line,
      "%" PRIu64 ",%" PRId64 ",%s,%s,%s,%s,%s,%s,%s,%u,%" PRIu32 ",%" PRIu64 ",%.9g,%.9g", seq,
      e.time_ns, toString(e.kind), toString(e.reason), toString(e.from), toString(e.to),
      control::toString(e.mode_from), control::toString(e.mode_to), control::toString(e.mode_cause),
      unsigned{e.motor}, e.request_id, e.value, static_cast<double>(e.peak_m_s2),
      static_cast<double>(e.delta_v_m_s));
  return std::string(line, n > 0 ? static_cast<std::size_t>(n) : 0U);
}

std::string CycleCsvReader::setHeader(std::string_view header_line) {
  const std::vector<std::string_view> names = cellsOf(header_line);
  cell_of_column_.assign(columns().size(), -1);
  for (std::size_t col = 0; col < columns().size(); ++col) {
    for (std::size_t cell = 0; cell < names.size(); ++cell) {
      if (names[cell] == columns()[col].name) {
        cell_of_column_[col] = static_cast<int>(cell);
        break;
      }
    }
    if (cell_of_column_[col] < 0) {
      return "the header has no column " + columns()[col].name;
    }
  }
  return {};
}

std::string CycleCsvReader::parse(std::string_view line, CycleRecord& out) const {
  const std::vector<std::string_view> cells = cellsOf(line);
  out = CycleRecord{};
  for (std::size_t col = 0; col < columns().size(); ++col) {
    const auto cell = static_cast<std::size_t>(cell_of_column_[col]);
    if (cell >= cells.size()) {
      return "column " + columns()[col].name + " missing (" + std::to_string(cells.size()) +
             " cells)";
    }
    if (!columns()[col].read(cells[cell], out)) {
      return "column " + columns()[col].name + ": '" + std::string(cells[cell]) +
             "' is not a valid value";
    }
  }
  return {};
}

CycleCsvRecorder::CycleCsvRecorder(std::FILE* file) : file_(file) {
  std::fprintf(file_, "%s\n", kCycleCsvHeader);
}

void CycleCsvRecorder::consume(const Record& record) {
  if (record.kind != Record::Kind::kCycle) {
    return;
  }
  std::fprintf(file_, "%s\n", cycleCsvLine(record.cycle).c_str());
  ++lines_;
}

}  // namespace qrecover::daemon
