#include "records/CycleCsvRecorder.hpp"

#include <charconv>
#include <cinttypes>
#include <functional>
#include <type_traits>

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
            const int n = precision < 0 ? std::snprintf(text, sizeof text, "%.9g", double{field(r)})
                                        : std::snprintf(text, sizeof text, "%.*f", precision,
                                                        double{field(r)});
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

std::vector<Column> makeColumns() {
  std::vector<Column> c;
  const auto axis = [](int i) { return std::string(1, "xyz"[i]); };
  // The original 38 columns, in their order and formats (qrecover-plot reads them by name).
  c.push_back(integer(
      "time_ns", [](auto& r) -> auto& { return r.time_ns; }));
  c.push_back(integer(
      "cycle", [](auto& r) -> auto& { return r.cycle; }));
  c.push_back(named<VehicleState>(
      "state", [](auto& r) -> auto& { return r.state; }, 4));
  c.push_back(named<ImuStatus>(
      "imu_status", [](auto& r) -> auto& { return r.imu_status; }, 4));
  c.push_back(integer(
      "imu_samples", [](auto& r) -> auto& { return r.imu_samples; }));
  c.push_back(integer(
      "imu_sample_time_ns", [](auto& r) -> auto& { return r.imu_sample_time_ns; }));
  c.push_back(integer(
      "imu_samples_total", [](auto& r) -> auto& { return r.imu_samples_total; }));
  c.push_back(integer(
      "imu_fifo_overflows", [](auto& r) -> auto& { return r.imu_fifo_overflows; }));
  c.push_back(integer(
      "imu_samples_lost", [](auto& r) -> auto& { return r.imu_samples_lost; }));
  c.push_back(integer(
      "imu_errors", [](auto& r) -> auto& { return r.imu_errors; }));
  for (int i = 0; i < 4; ++i) {
    c.push_back(real(
        std::string("q") + "wxyz"[i],
        [i](auto& r) -> auto& { return r.attitude_wxyz[static_cast<std::size_t>(i)]; }, 7));
  }
  for (int i = 0; i < 3; ++i) {
    c.push_back(real(
        "rate_" + axis(i),
        [i](auto& r) -> auto& { return r.rate_rad_s[static_cast<std::size_t>(i)]; }, 6));
  }
  for (int i = 0; i < 3; ++i) {
    c.push_back(real(
        std::string("accel_") + "ned"[i],
        [i](auto& r) -> auto& { return r.accel_world_m_s2[static_cast<std::size_t>(i)]; }, 5));
  }
  for (int i = 0; i < 3; ++i) {
    c.push_back(real(
        "bias_" + axis(i),
        [i](auto& r) -> auto& { return r.gyro_bias_rad_s[static_cast<std::size_t>(i)]; }, 6));
  }
  for (int m = 0; m < 4; ++m) {
    c.push_back(integer(
        "cmd" + std::to_string(m + 1), [m](auto& r) -> auto& {
          return r.command[static_cast<std::size_t>(m)];
        }));
  }
  for (int m = 0; m < 4; ++m) {
    c.push_back(integer(
        "rpm" + std::to_string(m + 1), [m](auto& r) -> auto& {
          return r.esc_rpm[static_cast<std::size_t>(m)];
        }));
  }
  c.push_back(integer(
      "late_wakeups", [](auto& r) -> auto& { return r.late_wakeups; }));
  c.push_back(integer(
      "missed_periods", [](auto& r) -> auto& { return r.missed_periods; }));
  c.push_back(named<control::FlightMode>(
      "mode", [](auto& r) -> auto& { return r.mode; }, 4));
  c.push_back(integer(
      "collision_active", [](auto& r) -> auto& { return r.collision_active; }));
  c.push_back(real(
      "horizontal_residual_m_s2", [](auto& r) -> auto& { return r.horizontal_residual_m_s2; }, 3));
  c.push_back(real(
      "collective_setpoint_n", [](auto& r) -> auto& { return r.collective_setpoint_n; }, 3));
  c.push_back(real(
      "battery_v", [](auto& r) -> auto& { return r.battery_voltage_v; }, 3));

  // Added with qrecover-replay: the rest of the record, floats exact.
  c.push_back(integer(
      "esc_stale_mask", [](auto& r) -> auto& { return r.esc_stale_mask; }));
  c.push_back(integer(
      "esc_error_mask", [](auto& r) -> auto& { return r.esc_error_mask; }));
  c.push_back(integer(
      "setpoint_from_stream", [](auto& r) -> auto& { return r.setpoint_from_stream; }));
  for (int i = 0; i < 4; ++i) {
    c.push_back(real(
        std::string("setpoint_q") + "wxyz"[i], [i](auto& r) -> auto& {
          return r.setpoint_attitude_wxyz[static_cast<std::size_t>(i)];
        }));
  }
  c.push_back(real(
      "setpoint_thrust", [](auto& r) -> auto& { return r.setpoint_collective_thrust; }));
  c.push_back(integer(
      "can_tx_dropped", [](auto& r) -> auto& { return r.can_tx_dropped; }));
  c.push_back(integer(
      "collision_strong", [](auto& r) -> auto& { return r.collision_strong; }));
  c.push_back(real(
      "collision_peak_m_s2", [](auto& r) -> auto& { return r.collision_peak_m_s2; }));
  c.push_back(real(
      "collision_delta_v_m_s", [](auto& r) -> auto& { return r.collision_delta_v_m_s; }));
  c.push_back(real(
      "guard_value", [](auto& r) -> auto& { return r.guard_value; }));
  for (int i = 0; i < 3; ++i) {
    c.push_back(real(
        "rate_sp_" + axis(i), [i](auto& r) -> auto& {
          return r.rate_setpoint_rad_s[static_cast<std::size_t>(i)];
        }));
  }
  for (int i = 0; i < 3; ++i) {
    c.push_back(real(
        "torque_sp_" + axis(i), [i](auto& r) -> auto& {
          return r.torque_setpoint_n_m[static_cast<std::size_t>(i)];
        }));
  }
  c.push_back(integer(
      "allocation_saturated", [](auto& r) -> auto& { return r.allocation_saturated; }));
  // Exact twins of the rounded original columns (replay compares these).
  for (int i = 0; i < 4; ++i) {
    c.push_back(real(
        std::string("q") + "wxyz"[i] + "_f", [i](auto& r) -> auto& {
          return r.attitude_wxyz[static_cast<std::size_t>(i)];
        }));
  }
  for (int i = 0; i < 3; ++i) {
    c.push_back(real(
        "rate_" + axis(i) + "_f", [i](auto& r) -> auto& {
          return r.rate_rad_s[static_cast<std::size_t>(i)];
        }));
  }
  for (int i = 0; i < 3; ++i) {
    c.push_back(real(
        std::string("accel_") + "ned"[i] + "_f", [i](auto& r) -> auto& {
          return r.accel_world_m_s2[static_cast<std::size_t>(i)];
        }));
  }
  for (int i = 0; i < 3; ++i) {
    c.push_back(real(
        "bias_" + axis(i) + "_f", [i](auto& r) -> auto& {
          return r.gyro_bias_rad_s[static_cast<std::size_t>(i)];
        }));
  }
  c.push_back(real(
      "horizontal_residual_f", [](auto& r) -> auto& { return r.horizontal_residual_m_s2; }));
  c.push_back(real(
      "collective_setpoint_f", [](auto& r) -> auto& { return r.collective_setpoint_n; }));
  c.push_back(real(
      "battery_v_f", [](auto& r) -> auto& { return r.battery_voltage_v; }));
  c.push_back(real(
      "hover_thrust_ratio_f", [](auto& r) -> auto& { return r.hover_thrust_ratio; }));
  for (int i = 0; i < 3; ++i) {
    c.push_back(real(
        "rate_integral_" + axis(i) + "_f", [i](auto& r) -> auto& {
          return r.rate_integral_n_m[static_cast<std::size_t>(i)];
        }));
  }

  // The cycle's inputs.
  c.push_back(integer(
      "imu_driver_running", [](auto& r) -> auto& { return r.imu_driver_running; }));
  for (int s = 0; s < static_cast<int>(kRecordedImuSamples); ++s) {
    const std::string p = "raw" + std::to_string(s) + "_";
    const auto k = static_cast<std::size_t>(s);
    c.push_back(integer(
        p + "dt_ns", [k](auto& r) -> auto& { return r.imu_raw[k].time_offset_ns; }));
    for (int i = 0; i < 3; ++i) {
      const auto a = static_cast<std::size_t>(i);
      c.push_back(integer(
          p + "a" + axis(i), [ k, a ](auto& r) -> auto& { return r.imu_raw[k].accel[a]; }));
    }
    for (int i = 0; i < 3; ++i) {
      const auto a = static_cast<std::size_t>(i);
      c.push_back(integer(
          p + "g" + axis(i), [ k, a ](auto& r) -> auto& { return r.imu_raw[k].gyro[a]; }));
    }
  }
  c.push_back(integer(
      "commands_taken", [](auto& r) -> auto& { return r.commands_taken; }));
  for (int n = 0; n < static_cast<int>(kRecordedCommands); ++n) {
    const std::string p = "command" + std::to_string(n) + "_";
    const auto k = static_cast<std::size_t>(n);
    c.push_back(integer(
        p + "kind", [k](auto& r) -> auto& { return r.commands[k].kind; }));
    c.push_back(integer(
        p + "request_id", [k](auto& r) -> auto& { return r.commands[k].request_id; }));
    for (int i = 0; i < 4; ++i) {
      const auto a = static_cast<std::size_t>(i);
      c.push_back(real(
          p + "q" + "wxyz"[i],
          [ k, a ](auto& r) -> auto& { return r.commands[k].attitude_wxyz[a]; }));
    }
    c.push_back(real(
        p + "thrust", [k](auto& r) -> auto& { return r.commands[k].collective_thrust; }));
  }
  for (int m = 0; m < 4; ++m) {
    const std::string p = "esc" + std::to_string(m + 1) + "_";
    const auto k = static_cast<std::size_t>(m);
    c.push_back(integer(
        p + "status_dt_ns", [k](auto& r) -> auto& { return r.esc[k].status_offset_ns; }));
    c.push_back(real(
        p + "voltage_v", [k](auto& r) -> auto& { return r.esc[k].voltage_v; }));
    c.push_back(integer(
        p + "errors", [k](auto& r) -> auto& { return r.esc[k].error_count; }));
    c.push_back(integer(
        p + "reboots", [k](auto& r) -> auto& { return r.esc[k].reboots; }));
  }
  c.push_back(integer(
      "foreign_raw_commands", [](auto& r) -> auto& { return r.foreign_raw_commands; }));
  c.push_back(integer(
      "foreign_raw_command_dt_ns",
      [](auto& r) -> auto& { return r.foreign_raw_command_offset_ns; }));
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
      unsigned{e.motor}, e.request_id, e.value, double{e.peak_m_s2}, double{e.delta_v_m_s});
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
