#pragma once
// The cycle record's one field table: every field of CycleRecord that leaves the loop, with its
// CSV columns (name, format), its member of the DDS type Cycle_ (telemetry/qrecover_msgs.idl),
// its unit and how qrecover-replay compares it. The CSV writer and reader
// (records/CycleCsvRecorder), the DDS mapping (telemetry/RecordMapping), the replay's
// comparison (tools/replay/Replay) and the readers' field table (CycleFieldsDoc.hpp, generated
// into build/docs/cycle-fields.md) come from it; tests/telemetry/cycle_fields_test.cpp fails
// when the IDL disagrees with it.
//
// Adding a field: the member in Records.hpp, a row at the end of QRECOVER_CYCLE_FIELDS (its DDS
// index the next number) and the member at the end of Cycle_ in the IDL: three files. The CSV
// gets its columns at the end, the DDS type its member at the end: readers that find columns by
// name, or read an older Cycle_, are not disturbed.
#include <array>
#include <cstddef>
#include <string>

#include "records/Records.hpp"

namespace qrecover::daemon::fields {

/// How a value is written in the CSV (and read back).
enum class CsvKind : std::uint8_t {
  kInteger,  ///< decimal; a flag as 0 or 1, an enumeration as its number
  kName,     ///< an enumeration by its name (toString)
  kFixed,    ///< a float with `decimals` decimals (the original, rounded columns)
  kExact,    ///< a float in 9 significant digits: reads back bit for bit
};
struct CsvFormat {
  CsvKind kind = CsvKind::kInteger;
  int decimals = 0;
};
inline constexpr CsvFormat kInteger{CsvKind::kInteger};
inline constexpr CsvFormat kName{CsvKind::kName};
inline constexpr CsvFormat kExact{CsvKind::kExact};
constexpr CsvFormat fixed(int decimals) {
  return {CsvKind::kFixed, decimals};
}

/// How qrecover-replay compares a replayed cycle's field with the recorded one: not at all (an
/// input the replay feeds in, a counter, an exact twin), or within |a - b| <= abs + rel max(|a|,
/// |b|) (abs = rel = 0: exactly, for integers, flags and modes).
struct Compare {
  bool compared = false;
  double abs = 0.0;
  double rel = 0.0;
};
inline constexpr Compare kNotCompared{};
inline constexpr Compare kExactly{true, 0.0, 0.0};
/// The recorded floats are float32 casts of the core's doubles: on the machine type that flew the
/// replay is bit for bit; the tolerance leaves a few ulps for another compiler or CPU.
constexpr Compare within(double abs) {
  return {true, abs, 1e-5};
}

/// One row: a CycleRecord member (a value or an array of values).
struct FieldSpec {
  int dds_index;           ///< its place among Cycle_'s members; -1: CSV only (an exact twin)
  const char* dds_name;    ///< its member of Cycle_
  const char* csv_prefix;  ///< column name; of an array: before each element's label
  const char* labels;      ///< "": a value; letters ("xyz"): one per element; "#0", "#1": numbers
  const char* csv_suffix;  ///< after each element's label
  CsvFormat csv;
  Compare compare;
  const char* unit;
};

/// One row of a struct that the record holds an array of (RawImuSample, Command, EscFeedback):
/// its columns are csv_prefix + element label + "_" + csv_name + sub-label.
struct SubFieldSpec {
  const char* dds_name;
  const char* csv_name;
  const char* labels;
  CsvFormat csv;
  const char* unit;
};

/// A row for an array of structs: its sub-table is given beside it.
struct NestedSpec {
  int dds_index;
  const char* dds_name;
  const char* dds_type;  ///< the IDL struct of one element
  const char* csv_prefix;
  const char* labels;
};

// FIELD(member, dds_index, dds_name, csv_prefix, labels, csv_suffix, csv_format, compare, unit)
// NESTED(member, dds_index, dds_name, dds_type, csv_prefix, labels, SUB_TABLE)
// In CSV order: the original 38 columns first (names and formats unchanged), then the rest of
// the record, the exact twins of the rounded originals (dds_index -1), then the cycle's inputs.
#define QRECOVER_CYCLE_FIELDS(FIELD, NESTED)                                                       \
  FIELD(time_ns, 0, time_ns, "time_ns", "", "", kInteger, kNotCompared, "ns")                      \
  FIELD(cycle, 1, cycle, "cycle", "", "", kInteger, kNotCompared, "")                              \
  FIELD(state, 2, vehicle_state, "state", "", "", kName, kExactly, "")                             \
  FIELD(imu_status, 4, imu_status, "imu_status", "", "", kName, kExactly, "")                      \
  FIELD(imu_samples, 5, imu_samples, "imu_samples", "", "", kInteger, kNotCompared, "")            \
  FIELD(imu_sample_time_ns, 6, imu_sample_time_ns, "imu_sample_time_ns", "", "", kInteger,         \
        kNotCompared, "ns")                                                                        \
  FIELD(imu_samples_total, 34, imu_samples_total, "imu_samples_total", "", "", kInteger,           \
        kNotCompared, "")                                                                          \
  FIELD(imu_fifo_overflows, 35, imu_fifo_overflows, "imu_fifo_overflows", "", "", kInteger,        \
        kNotCompared, "")                                                                          \
  FIELD(imu_samples_lost, 36, imu_samples_lost, "imu_samples_lost", "", "", kInteger,              \
        kNotCompared, "")                                                                          \
  FIELD(imu_errors, 37, imu_errors, "imu_errors", "", "", kInteger, kNotCompared, "")              \
  FIELD(attitude_wxyz, 10, attitude_wxyz, "q", "wxyz", "", fixed(7), within(1e-6), "")             \
  FIELD(rate_rad_s, 11, rate_rad_s, "rate_", "xyz", "", fixed(6), within(1e-5), "rad/s")           \
  FIELD(accel_world_m_s2, 12, accel_world_m_s2, "accel_", "ned", "", fixed(5), within(1e-4),       \
        "m/s^2")                                                                                   \
  FIELD(gyro_bias_rad_s, 13, gyro_bias_rad_s, "bias_", "xyz", "", fixed(6), within(1e-6), "rad/s") \
  FIELD(command, 24, motor_command, "cmd", "#1", "", kInteger, kExactly, "0..8191")                \
  FIELD(esc_rpm, 25, esc_rpm, "rpm", "#1", "", kInteger, kNotCompared, "rpm")                      \
  FIELD(late_wakeups, 31, late_wakeups, "late_wakeups", "", "", kInteger, kNotCompared, "")        \
  FIELD(missed_periods, 32, missed_periods, "missed_periods", "", "", kInteger, kNotCompared, "")  \
  FIELD(mode, 3, mode, "mode", "", "", kName, kExactly, "")                                        \
  FIELD(collision_active, 14, collision_active, "collision_active", "", "", kInteger, kExactly,    \
        "")                                                                                        \
  FIELD(horizontal_residual_m_s2, 16, horizontal_residual_m_s2, "horizontal_residual_m_s2", "",    \
        "", fixed(3), within(1e-4), "m/s^2")                                                       \
  FIELD(collective_setpoint_n, 22, collective_setpoint_n, "collective_setpoint_n", "", "",         \
        fixed(3), within(1e-5), "N")                                                               \
  FIELD(battery_voltage_v, 28, battery_voltage_v, "battery_v", "", "", fixed(3), kNotCompared,     \
        "V")                                                                                       \
  FIELD(esc_stale_mask, 26, esc_stale_mask, "esc_stale_mask", "", "", kInteger, kExactly, "")      \
  FIELD(esc_error_mask, 27, esc_error_mask, "esc_error_mask", "", "", kInteger, kNotCompared, "")  \
  FIELD(setpoint_from_stream, 7, setpoint_from_stream, "setpoint_from_stream", "", "", kInteger,   \
        kExactly, "")                                                                              \
  FIELD(setpoint_attitude_wxyz, 8, setpoint_attitude_wxyz, "setpoint_q", "wxyz", "", kExact,       \
        kNotCompared, "")                                                                          \
  FIELD(setpoint_collective_thrust, 9, setpoint_collective_thrust, "setpoint_thrust", "", "",      \
        kExact, kNotCompared, "0..1")                                                              \
  FIELD(can_tx_dropped, 33, can_tx_dropped, "can_tx_dropped", "", "", kInteger, kNotCompared, "")  \
  FIELD(collision_strong, 15, collision_strong, "collision_strong", "", "", kInteger, kExactly,    \
        "")                                                                                        \
  FIELD(collision_peak_m_s2, 17, collision_peak_m_s2, "collision_peak_m_s2", "", "", kExact,       \
        within(1e-4), "m/s^2")                                                                     \
  FIELD(collision_delta_v_m_s, 18, collision_delta_v_m_s, "collision_delta_v_m_s", "", "", kExact, \
        within(1e-5), "m/s")                                                                       \
  FIELD(guard_value, 19, guard_value, "guard_value", "", "", kExact, within(1e-5), "")             \
  FIELD(rate_setpoint_rad_s, 20, rate_setpoint_rad_s, "rate_sp_", "xyz", "", kExact, within(1e-5), \
        "rad/s")                                                                                   \
  FIELD(torque_setpoint_n_m, 21, torque_setpoint_n_m, "torque_sp_", "xyz", "", kExact,             \
        within(1e-7), "N m")                                                                       \
  FIELD(allocation_saturated, 23, allocation_saturated, "allocation_saturated", "", "", kInteger,  \
        kExactly, "")                                                                              \
  FIELD(attitude_wxyz, -1, attitude_wxyz, "q", "wxyz", "_f", kExact, kNotCompared, "")             \
  FIELD(rate_rad_s, -1, rate_rad_s, "rate_", "xyz", "_f", kExact, kNotCompared, "rad/s")           \
  FIELD(accel_world_m_s2, -1, accel_world_m_s2, "accel_", "ned", "_f", kExact, kNotCompared,       \
        "m/s^2")                                                                                   \
  FIELD(gyro_bias_rad_s, -1, gyro_bias_rad_s, "bias_", "xyz", "_f", kExact, kNotCompared, "rad/s") \
  FIELD(horizontal_residual_m_s2, -1, horizontal_residual_m_s2, "horizontal_residual_f", "", "",   \
        kExact, kNotCompared, "m/s^2")                                                             \
  FIELD(collective_setpoint_n, -1, collective_setpoint_n, "collective_setpoint_f", "", "", kExact, \
        kNotCompared, "N")                                                                         \
  FIELD(battery_voltage_v, -1, battery_voltage_v, "battery_v_f", "", "", kExact, kNotCompared,     \
        "V")                                                                                       \
  FIELD(hover_thrust_ratio, 29, hover_thrust_ratio, "hover_thrust_ratio_f", "", "", kExact,        \
        kNotCompared, "")                                                                          \
  FIELD(rate_integral_n_m, 30, rate_integral_n_m, "rate_integral_", "xyz", "_f", kExact,           \
        kNotCompared, "N m")                                                                       \
  FIELD(imu_driver_running, 38, imu_driver_running, "imu_driver_running", "", "", kInteger,        \
        kNotCompared, "")                                                                          \
  NESTED(imu_raw, 39, imu_raw, "ImuRaw_", "raw", "#0", QRECOVER_IMU_RAW_FIELDS)                    \
  FIELD(commands_taken, 40, commands_taken, "commands_taken", "", "", kInteger, kNotCompared, "")  \
  NESTED(commands, 41, commands, "Command_", "command", "#0", QRECOVER_COMMAND_FIELDS)             \
  NESTED(esc, 42, esc, "EscFeedback_", "esc", "#1", QRECOVER_ESC_FEEDBACK_FIELDS)                  \
  FIELD(foreign_raw_commands, 43, foreign_raw_commands, "foreign_raw_commands", "", "", kInteger,  \
        kNotCompared, "")                                                                          \
  FIELD(foreign_raw_command_offset_ns, 44, foreign_raw_command_offset_ns,                          \
        "foreign_raw_command_dt_ns", "", "", kInteger, kNotCompared, "ns")

// SUB(member, dds_name, csv_name, labels, csv_format, unit), in CSV and IDL order alike.
#define QRECOVER_IMU_RAW_FIELDS(SUB)                               \
  SUB(time_offset_ns, time_offset_ns, "dt_ns", "", kInteger, "ns") \
  SUB(accel, accel, "a", "xyz", kInteger, "2048/g")                \
  SUB(gyro, gyro, "g", "xyz", kInteger, "16.4/(deg/s)")

#define QRECOVER_COMMAND_FIELDS(SUB)                          \
  SUB(kind, kind, "kind", "", kInteger, "")                   \
  SUB(request_id, request_id, "request_id", "", kInteger, "") \
  SUB(attitude_wxyz, attitude_wxyz, "q", "wxyz", kExact, "")  \
  SUB(collective_thrust, collective_thrust, "thrust", "", kExact, "0..1")

#define QRECOVER_ESC_FEEDBACK_FIELDS(SUB)                                     \
  SUB(status_offset_ns, status_offset_ns, "status_dt_ns", "", kInteger, "ns") \
  SUB(voltage_v, voltage_v, "voltage_v", "", kExact, "V")                     \
  SUB(error_count, error_count, "errors", "", kInteger, "")                   \
  SUB(reboots, reboots, "reboots", "", kInteger, "")

/// Calls visitor.field(&CycleRecord::m, FieldSpec) for each value row and
/// visitor.nested(&CycleRecord::m, NestedSpec, sub) for each array of structs, in CSV order;
/// `sub(v)` then calls v(&Element::m, SubFieldSpec) for each row of the element's struct.
template <class Visitor>
void forEachCycleField(Visitor&& visitor) {
#define QRECOVER_VISIT_FIELD(member, dds_index, dds_name, prefix, labels, suffix, csv, compare, \
                             unit)                                                              \
  visitor.field(&CycleRecord::member,                                                           \
                FieldSpec{dds_index, #dds_name, prefix, labels, suffix, csv, compare, unit});
#define QRECOVER_VISIT_SUB(member, dds_name, csv_name, labels, csv, unit) \
  v(&Element::member, SubFieldSpec{#dds_name, csv_name, labels, csv, unit});
#define QRECOVER_VISIT_NESTED(member, dds_index, dds_name, dds_type, prefix, labels, SUB_TABLE)    \
  visitor.nested(&CycleRecord::member, NestedSpec{dds_index, #dds_name, dds_type, prefix, labels}, \
                 [](auto&& v) {                                                                    \
                   using Element = typename decltype(CycleRecord::member)::value_type;             \
                   SUB_TABLE(QRECOVER_VISIT_SUB)                                                   \
                 });
  QRECOVER_CYCLE_FIELDS(QRECOVER_VISIT_FIELD, QRECOVER_VISIT_NESTED)
#undef QRECOVER_VISIT_FIELD
#undef QRECOVER_VISIT_SUB
#undef QRECOVER_VISIT_NESTED
}

/// Cycle_'s member order, as the table's dds_index column gives it: each of 0..N-1 once.
#define QRECOVER_DDS_INDEX_OF_FIELD(member, dds_index, ...) dds_index,
#define QRECOVER_DDS_INDEX_OF_NESTED(member, dds_index, ...) dds_index,
inline constexpr int kDdsIndices[] = {
    QRECOVER_CYCLE_FIELDS(QRECOVER_DDS_INDEX_OF_FIELD, QRECOVER_DDS_INDEX_OF_NESTED)};
#undef QRECOVER_DDS_INDEX_OF_FIELD
#undef QRECOVER_DDS_INDEX_OF_NESTED

constexpr bool ddsIndicesArePlaces() {
  int members = 0;
  for (const int index : kDdsIndices) {
    members += index >= 0 ? 1 : 0;
  }
  for (int place = 0; place < members; ++place) {
    int found = 0;
    for (const int index : kDdsIndices) {
      found += index == place ? 1 : 0;
    }
    if (found != 1) {
      return false;
    }
  }
  return true;
}
static_assert(ddsIndicesArePlaces(), "every dds_index 0..N-1 exactly once (-1: CSV only)");

/// The label of element `i` of an array row ("" for a value).
inline std::string elementLabel(const char* labels, std::size_t i) {
  if (labels[0] == '\0') {
    return {};
  }
  if (labels[0] == '#') {
    return std::to_string(i + static_cast<std::size_t>(labels[1] - '0'));
  }
  return std::string(1, labels[i]);
}

}  // namespace qrecover::daemon::fields
