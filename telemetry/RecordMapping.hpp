#pragma once
// The loop's records (records/Records.hpp) as the DDS types of telemetry/qrecover_msgs.idl.
// Plain field copies: no allocation (the strings are bounded char arrays).
#include <cstdint>

#include "qrecover_msgs.h"
#include "records/Records.hpp"

namespace qrecover::telemetry {

using CycleMsg = qrecover_msgs_msg_dds__Cycle_;
using StateMsg = qrecover_msgs_msg_dds__State_;
using EventMsg = qrecover_msgs_msg_dds__Event_;
using HealthMsg = qrecover_msgs_msg_dds__Health_;
using InfoMsg = qrecover_msgs_msg_dds__Info_;

/// Cycles a State_ can carry (the IDL's sequence bound).
inline constexpr std::uint32_t kStateBatchMax = 50;

void toCycleMsg(const daemon::CycleRecord& record, CycleMsg& out) noexcept;

/// The inverse of toCycleMsg (a subscriber's view: qrecover-recorder): every field round-trips.
[[nodiscard]] daemon::CycleRecord toCycleRecord(const CycleMsg& msg) noexcept;

/// The inverse of toEventMsg, without the names.
[[nodiscard]] daemon::EventRecord toEventRecord(const EventMsg& msg) noexcept;

/// Event_.seq is the loop's number of the event (EventRecord::seq).
void toEventMsg(const daemon::EventRecord& record, EventMsg& out) noexcept;

/// Copies `text` into a bounded IDL string (char[N + 1]), cut to fit, always terminated.
template <std::size_t N>
void copyBounded(char (&out)[N], const char* text) noexcept {
  std::size_t i = 0;
  for (; text != nullptr && text[i] != '\0' && i + 1 < N; ++i) {
    out[i] = text[i];
  }
  out[i] = '\0';
}

}  // namespace qrecover::telemetry
