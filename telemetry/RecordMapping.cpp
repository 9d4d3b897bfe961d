#include "telemetry/RecordMapping.hpp"

#include <algorithm>
#include <array>
#include <type_traits>

#include "control/FlightModeTypes.hpp"
#include "records/CycleFields.hpp"

namespace qrecover::telemetry {
namespace {

template <class E>
std::uint8_t code(E value) noexcept {
  return static_cast<std::uint8_t>(value);
}

template <class E>
E as(std::uint8_t value) noexcept {
  return static_cast<E>(value);
}

void copyValue(const daemon::RawImuSample& from, qrecover_msgs_msg_dds__ImuRaw_& to) noexcept;
void copyValue(const qrecover_msgs_msg_dds__ImuRaw_& from, daemon::RawImuSample& to) noexcept;
void copyValue(const daemon::Command& from, qrecover_msgs_msg_dds__Command_& to) noexcept;
void copyValue(const qrecover_msgs_msg_dds__Command_& from, daemon::Command& to) noexcept;
void copyValue(const daemon::EscFeedback& from, qrecover_msgs_msg_dds__EscFeedback_& to) noexcept;
void copyValue(const qrecover_msgs_msg_dds__EscFeedback_& from, daemon::EscFeedback& to) noexcept;

// Each row of the field table copied both ways: a value (with an enumeration as its uint8), an
// array, or an array of structs element by element through its sub-table. The static_asserts
// make a row whose C++ type and IDL type differ fail to compile.
template <class R, class M>
void copyValue(const R& from, M& to) noexcept {
  if constexpr (std::is_enum_v<R>) {
    static_assert(std::is_same_v<M, std::uint8_t>, "an enumeration travels as uint8");
    to = code(from);
  } else if constexpr (std::is_enum_v<M>) {
    static_assert(std::is_same_v<R, std::uint8_t>, "an enumeration travels as uint8");
    to = as<M>(from);
  } else {
    static_assert(std::is_same_v<R, M>, "the record's and the IDL's types differ");
    to = from;
  }
}

template <class T, std::size_t N, class M>
void copyValue(const std::array<T, N>& from, M (&to)[N]) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    copyValue(from[i], to[i]);
  }
}

template <class M, std::size_t N, class T>
void copyValue(const M (&from)[N], std::array<T, N>& to) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    copyValue(from[i], to[i]);
  }
}

#define QRECOVER_TO_MSG_SUB(member, dds_name, ...) copyValue(from.member, to.dds_name);
#define QRECOVER_TO_RECORD_SUB(member, dds_name, ...) copyValue(from.dds_name, to.member);

void copyValue(const daemon::RawImuSample& from, qrecover_msgs_msg_dds__ImuRaw_& to) noexcept {
  QRECOVER_IMU_RAW_FIELDS(QRECOVER_TO_MSG_SUB)
}
void copyValue(const qrecover_msgs_msg_dds__ImuRaw_& from, daemon::RawImuSample& to) noexcept {
  QRECOVER_IMU_RAW_FIELDS(QRECOVER_TO_RECORD_SUB)
}
void copyValue(const daemon::Command& from, qrecover_msgs_msg_dds__Command_& to) noexcept {
  QRECOVER_COMMAND_FIELDS(QRECOVER_TO_MSG_SUB)
}
void copyValue(const qrecover_msgs_msg_dds__Command_& from, daemon::Command& to) noexcept {
  QRECOVER_COMMAND_FIELDS(QRECOVER_TO_RECORD_SUB)
}
void copyValue(const daemon::EscFeedback& from, qrecover_msgs_msg_dds__EscFeedback_& to) noexcept {
  QRECOVER_ESC_FEEDBACK_FIELDS(QRECOVER_TO_MSG_SUB)
}
void copyValue(const qrecover_msgs_msg_dds__EscFeedback_& from, daemon::EscFeedback& to) noexcept {
  QRECOVER_ESC_FEEDBACK_FIELDS(QRECOVER_TO_RECORD_SUB)
}

#undef QRECOVER_TO_MSG_SUB
#undef QRECOVER_TO_RECORD_SUB

}  // namespace

// The exact twins (dds_index -1) are CSV columns of a field Cycle_ carries once: skipped.
#define QRECOVER_TO_MSG(member, dds_index, dds_name, ...) \
  if constexpr ((dds_index) >= 0) {                       \
    copyValue(r.member, out.dds_name);                    \
  }
#define QRECOVER_TO_RECORD(member, dds_index, dds_name, ...) \
  if constexpr ((dds_index) >= 0) {                          \
    copyValue(m.dds_name, r.member);                         \
  }

void toCycleMsg(const daemon::CycleRecord& r,
                CycleMsg& out) noexcept {QRECOVER_CYCLE_FIELDS(QRECOVER_TO_MSG, QRECOVER_TO_MSG)}

daemon::CycleRecord toCycleRecord(const CycleMsg& m) noexcept {
  daemon::CycleRecord r{};
  QRECOVER_CYCLE_FIELDS(QRECOVER_TO_RECORD, QRECOVER_TO_RECORD)
  return r;
}

#undef QRECOVER_TO_MSG
#undef QRECOVER_TO_RECORD

daemon::EventRecord toEventRecord(const EventMsg& m) noexcept {
  return daemon::EventRecord{.time_ns = m.time_ns,
                             .kind = as<daemon::EventKind>(m.kind),
                             .reason = as<daemon::Reason>(m.reason),
                             .from = as<daemon::VehicleState>(m.state_from),
                             .to = as<daemon::VehicleState>(m.state_to),
                             .motor = m.motor,
                             .request_id = m.request_id,
                             .value = m.value,
                             .mode_from = as<control::FlightMode>(m.mode_from),
                             .mode_to = as<control::FlightMode>(m.mode_to),
                             .mode_cause = as<control::ModeCause>(m.mode_cause),
                             .peak_m_s2 = m.peak_m_s2,
                             .delta_v_m_s = m.delta_v_m_s,
                             .seq = m.seq};
}

void toEventMsg(const daemon::EventRecord& r, EventMsg& out) noexcept {
  out.seq = r.seq;
  out.time_ns = r.time_ns;
  out.kind = code(r.kind);
  copyBounded(out.kind_name, daemon::toString(r.kind));
  out.reason = code(r.reason);
  copyBounded(out.reason_name, daemon::toString(r.reason));
  out.state_from = code(r.from);
  out.state_to = code(r.to);
  out.mode_from = code(r.mode_from);
  out.mode_to = code(r.mode_to);
  out.mode_cause = code(r.mode_cause);
  copyBounded(out.mode_cause_name, control::toString(r.mode_cause));
  out.motor = r.motor;
  out.request_id = r.request_id;
  out.value = r.value;
  out.peak_m_s2 = r.peak_m_s2;
  out.delta_v_m_s = r.delta_v_m_s;
}

}  // namespace qrecover::telemetry
