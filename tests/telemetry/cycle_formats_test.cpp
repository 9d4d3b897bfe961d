// The cycle record's two wire formats, pinned: the CSV (header and a line) and the DDS Cycle_
// sample of one record whose every byte is set. The digests were taken from the hand-written
// writers before the field table (records/CycleFields.hpp) replaced them, over what they
// wrote: the first 238 columns, Cycle_ up to foreign_raw_command_offset_ns. Both formats only
// grow at the end (a new row of the table), so a new field leaves these alone; a change of what
// was there shows here first, and must say why in this file.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "records/CycleCsvRecorder.hpp"
#include "telemetry/RecordMapping.hpp"

namespace qrecover::telemetry {
namespace {

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char c : bytes) {
    hash = (hash ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  }
  return hash;
}

// Every byte from a fixed sequence in 0..0x7e (so every float is finite), then the flags and the
// enumerations set to values they can hold.
daemon::CycleRecord everyByteSet() {
  daemon::CycleRecord r;
  auto* bytes = reinterpret_cast<unsigned char*>(&r);
  std::uint32_t state = 12345;
  for (std::size_t i = 0; i < sizeof r; ++i) {
    state = state * 1664525U + 1013904223U;
    bytes[i] = static_cast<unsigned char>((state >> 24) % 0x7f);
  }
  r.state = daemon::VehicleState::kFailsafe;
  r.imu_status = daemon::ImuStatus::kCalibrating;
  r.mode = control::FlightMode::kRecovery;
  r.setpoint_from_stream = true;
  r.bus_listening = false;
  r.collision_active = true;
  r.collision_strong = false;
  r.allocation_saturated = true;
  r.imu_driver_running = true;
  for (std::size_t i = 0; i < r.commands.size(); ++i) {
    r.commands[i].kind = static_cast<daemon::CommandKind>(i);
  }
  return r;
}

constexpr std::size_t kPinnedColumns = 238;
constexpr std::size_t kPinnedBytes = offsetof(CycleMsg, foreign_raw_command_offset_ns) + 4;

// The first `cells` comma-separated cells of `line`.
std::string firstCells(std::string_view line, std::size_t cells) {
  std::size_t end = std::string_view::npos;
  for (std::size_t i = 0, from = 0; i < cells; ++i, from = end + 1) {
    end = line.find(',', from);
    if (end == std::string_view::npos) {
      break;
    }
  }
  return std::string(line.substr(0, end));
}

std::string messageBytes(const daemon::CycleRecord& r) {
  CycleMsg msg;
  std::memset(&msg, 0, sizeof msg);  // the padding too
  toCycleMsg(r, msg);
  return {reinterpret_cast<const char*>(&msg), kPinnedBytes};
}

TEST(CycleFormats, TheCsvIsByteForByteAsBefore) {
  const daemon::CycleRecord r = everyByteSet();
  const std::string header = firstCells(daemon::kCycleCsvHeader, kPinnedColumns);
  const std::string line = firstCells(daemon::cycleCsvLine(r), kPinnedColumns);
  EXPECT_EQ(fnv1a64(header), 0x5f52b528b2931586ULL) << header;
  EXPECT_EQ(fnv1a64(line), 0xee6f70ab2e554b62ULL) << line;
}

TEST(CycleFormats, TheDdsSampleIsByteForByteAsBefore) {
  const daemon::CycleRecord r = everyByteSet();
  EXPECT_EQ(fnv1a64(messageBytes(r)), 0x44c065c604971bafULL);
  CycleMsg msg{};
  toCycleMsg(r, msg);
  EXPECT_EQ(daemon::cycleCsvLine(toCycleRecord(msg)), daemon::cycleCsvLine(r));
}

}  // namespace
}  // namespace qrecover::telemetry
