// qrecover-esc on a vcan interface, run as a user would: the frames `raw` puts on the bus,
// decoded bit by bit against the DroneCAN layout (reference sheet §3); its refusal to run while
// another process commands the ESCs; and `motor` spinning one emulated ESC of qrecover-emu.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "can/SocketCanTransport.hpp"
#include "tests/support/CsvTable.hpp"
#include "tests/support/VcanLink.hpp"
#include "tests/vcan/emu_process.hpp"

namespace qrecover {
namespace {

using testing::ChildProcess;
using testing::monotonicNs;
using testing::VcanLink;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000 * kMs;

#define REQUIRE_VCAN_HERE()                                                           \
  if (!VcanLink::available()) {                                                       \
    GTEST_SKIP() << "this kernel cannot create vcan interfaces: run in tools/vm-run"; \
  }

// The fields of a 29-bit DroneCAN message frame id, taken apart by hand:
// priority(5) << 24 | data_type_id(16) << 8 | service_not_message(1) << 7 | source_node(7).
struct IdFields {
  unsigned priority, data_type_id, service, source;
};
IdFields fieldsOf(std::uint32_t id) {
  return {id >> 24 & 0x1FU, id >> 8 & 0xFFFFU, id >> 7 & 1U, id & 0x7FU};
}

// `count` bits of `data` from bit `offset`, most significant bit of each byte first, as DroneCAN
// packs its bit stream.
unsigned bitsAt(const can::CanFrame& frame, unsigned offset, unsigned count) {
  unsigned value = 0;
  for (unsigned i = 0; i < count; ++i) {
    const unsigned bit = offset + i;
    value = value << 1 | ((frame.data[bit / 8] >> (7 - bit % 8)) & 1U);
  }
  return value;
}

// The four int14 of a RawCommand payload: each is its low 8 bits, then its top 6 bits (an
// integer's bytes little-endian, the partial last byte in the high bits), back to back.
std::vector<int> rawCommandsOf(const can::CanFrame& frame) {
  std::vector<int> commands;
  for (unsigned i = 0; i < 4; ++i) {
    const unsigned low = bitsAt(frame, i * 14, 8);
    const unsigned high = bitsAt(frame, i * 14 + 8, 6);
    int value = static_cast<int>(high << 8 | low);
    if (value & 0x2000) {
      value -= 0x4000;  // two's complement over 14 bits
    }
    commands.push_back(value);
  }
  return commands;
}

// Every frame on the interface while `child` runs, and `linger_ns` after.
std::vector<can::CanFrame> captureWhileRunning(can::SocketCanTransport& capture,
                                               ChildProcess& child, std::int64_t timeout_ns,
                                               std::int64_t linger_ns = 200 * kMs) {
  std::vector<can::CanFrame> frames;
  can::CanFrame frame;
  const std::int64_t deadline = monotonicNs() + timeout_ns;
  std::int64_t stop_at = deadline;
  while (monotonicNs() < stop_at) {
    while (capture.receive(frame)) {
      frames.push_back(frame);
    }
    if (stop_at == deadline && !child.running()) {
      stop_at = monotonicNs() + linger_ns;
    }
    testing::sleepNs(kMs);
  }
  return frames;
}

can::SocketCanTransport openCapture(const std::string& interface) {
  std::string error;
  std::optional<can::SocketCanTransport> transport =
      can::SocketCanTransport::open(interface, {}, &error);
  if (!transport) {
    ADD_FAILURE() << error;
    std::abort();
  }
  return std::move(*transport);
}

TEST(EscBenchVcan, RawSendsArmedThenTheCommandsInTheDroneCanLayoutThenZerosAndDisarmed) {
  REQUIRE_VCAN_HERE();
  VcanLink vcan("qrescb0");
  can::SocketCanTransport capture = openCapture(vcan.name());
  ChildProcess tool({QRECOVER_ESC_PATH, "--interface", vcan.name(), "--duration", "0.5", "raw",
                     "1000", "-1000", "8191", "-8192"});
  ASSERT_TRUE(tool.started());
  const std::vector<can::CanFrame> frames = captureWhileRunning(capture, tool, 60 * kS);
  ASSERT_EQ(tool.wait(10 * kS), std::optional<int>(0)) << tool.output();

  enum class Kind { kArmed, kDisarmed, kZeros, kCommands };
  std::vector<Kind> kinds;
  unsigned raw_transfer_id = 0, arming_transfer_id = 0;
  for (const can::CanFrame& frame : frames) {
    const IdFields id = fieldsOf(frame.id);
    SCOPED_TRACE("frame " + std::to_string(kinds.size()));
    ASSERT_EQ(id.source, 126U);  // the tool's node id; nothing else is on this bus
    ASSERT_EQ(id.service, 0U);   // a message, not a service
    const std::uint8_t tail = frame.data[frame.dlc - 1U];
    // Single-frame transfers: start and end of transfer set, toggle 0, then the transfer id.
    ASSERT_EQ(tail & 0xE0U, 0xC0U);
    if (id.data_type_id == 1030) {  // uavcan.equipment.esc.RawCommand
      EXPECT_EQ(id.priority, 0U);
      ASSERT_EQ(frame.dlc, 8);  // 4 x 14 bits = 56 bits = 7 bytes, and the tail
      EXPECT_EQ(tail & 0x1FU, raw_transfer_id % 32U);  // counting per type, wrapping at 31
      ++raw_transfer_id;
      const std::vector<int> commands = rawCommandsOf(frame);
      if (commands == std::vector<int>{0, 0, 0, 0}) {
        kinds.push_back(Kind::kZeros);
      } else {
        EXPECT_EQ(commands, (std::vector<int>{1000, -1000, 8191, -8192}));
        // The same, as bytes: 11101000 00001100 01100011 11001111 11110111 11000000 00100000.
        EXPECT_EQ(std::vector<std::uint8_t>(frame.data.begin(), frame.data.begin() + 7),
                  (std::vector<std::uint8_t>{0xE8, 0x0C, 0x63, 0xCF, 0xF7, 0xC0, 0x20}));
        kinds.push_back(Kind::kCommands);
      }
    } else if (id.data_type_id == 1100) {  // uavcan.equipment.safety.ArmingStatus
      ASSERT_EQ(frame.dlc, 2);             // uint8 status, and the tail
      EXPECT_EQ(tail & 0x1FU, arming_transfer_id % 32U);
      ++arming_transfer_id;
      ASSERT_TRUE(frame.data[0] == 255 || frame.data[0] == 0) << int{frame.data[0]};
      kinds.push_back(frame.data[0] == 255 ? Kind::kArmed : Kind::kDisarmed);
    } else {
      ADD_FAILURE() << "unexpected data type " << id.data_type_id;
    }
  }

  // Armed first; zeros before any command; after the last command only zeros, then DISARMED.
  ASSERT_FALSE(kinds.empty());
  EXPECT_EQ(kinds.front(), Kind::kArmed);
  std::size_t first_command = 0;
  while (first_command < kinds.size() && kinds[first_command] != Kind::kCommands) {
    EXPECT_NE(kinds[first_command], Kind::kDisarmed);
    ++first_command;
  }
  ASSERT_LT(first_command, kinds.size());
  EXPECT_NE(std::find(kinds.begin(), kinds.begin() + static_cast<std::ptrdiff_t>(first_command),
                      Kind::kZeros),
            kinds.begin() + static_cast<std::ptrdiff_t>(first_command));
  std::size_t last_command = kinds.size() - 1;
  while (kinds[last_command] != Kind::kCommands) {
    --last_command;
  }
  std::size_t i = last_command + 1;
  std::size_t tail_zeros = 0;
  while (i < kinds.size() && kinds[i] == Kind::kZeros) {
    ++tail_zeros;
    ++i;
  }
  EXPECT_GT(tail_zeros, 0U);
  ASSERT_LT(i, kinds.size());
  for (; i < kinds.size(); ++i) {
    EXPECT_EQ(kinds[i], Kind::kDisarmed) << "after the zeros, only DISARMED";
  }
  EXPECT_EQ(kinds.back(), Kind::kDisarmed);
}

TEST(EscBenchVcan, RefusesToRunWhileAnotherProcessSendsRawCommand) {
  REQUIRE_VCAN_HERE();
  VcanLink vcan("qrescb1");
  can::SocketCanTransport capture = openCapture(vcan.name());
  // The first bench tool (node 127) becomes the master of the bus.
  ChildProcess first({QRECOVER_ESC_PATH, "--interface", vcan.name(), "--node-id", "127",
                      "--duration", "60", "raw", "0", "0", "0", "0"});
  ASSERT_TRUE(first.started());
  bool commanding = false;
  can::CanFrame frame;
  for (const std::int64_t deadline = monotonicNs() + 60 * kS;
       !commanding && monotonicNs() < deadline;) {
    while (capture.receive(frame)) {
      const IdFields id = fieldsOf(frame.id);
      commanding = commanding || (id.data_type_id == 1030 && id.source == 127);
    }
    testing::sleepNs(kMs);
  }
  ASSERT_TRUE(commanding) << first.output();

  ChildProcess second(
      {QRECOVER_ESC_PATH, "--interface", vcan.name(), "raw", "100", "100", "100", "100"});
  ASSERT_TRUE(second.started());
  const std::vector<can::CanFrame> during = captureWhileRunning(capture, second, 60 * kS);
  EXPECT_EQ(second.wait(10 * kS), std::optional<int>(3)) << second.output();
  EXPECT_NE(second.output().find("node 127 is sending RawCommand"), std::string::npos)
      << second.output();
  EXPECT_NE(second.output().find("refusing to run"), std::string::npos);
  for (const can::CanFrame& seen : during) {
    EXPECT_NE(fieldsOf(seen.id).source, 126U) << "the refusing tool sent a frame";
  }

  first.signal(SIGTERM);  // Ctrl-C for the first: it stops with zeros and DISARMED
  const std::vector<can::CanFrame> after = captureWhileRunning(capture, first, 60 * kS);
  EXPECT_EQ(first.wait(10 * kS), std::optional<int>(0)) << first.output();
  EXPECT_NE(first.output().find("interrupted"), std::string::npos) << first.output();
  ASSERT_FALSE(after.empty());
  const IdFields last = fieldsOf(after.back().id);
  EXPECT_EQ(last.data_type_id, 1100U);
  EXPECT_EQ(after.back().data[0], 0);  // DISARMED
}

TEST(EscBenchVcan, MotorSpinsOneEmulatedEscAndStopsIt) {
  REQUIRE_VCAN_HERE();
  VcanLink vcan("qrescb2");
  testing::ScratchDir scratch;
  const std::filesystem::path trace = scratch.path() / "trace.csv";
  ChildProcess emu({QRECOVER_EMU_PATH, "--config", QRECOVER_SHIPPED_CONFIG, "--interface",
                    vcan.name(), "--trace", trace.string(), "--no-imu"});
  ASSERT_TRUE(emu.waitForOutput("ready on", 30 * kS)) << emu.output();

  ChildProcess tool({QRECOVER_ESC_PATH, "--config", QRECOVER_SHIPPED_CONFIG, "--interface",
                     vcan.name(), "--duration", "1", "motor", "2", "50"});
  EXPECT_EQ(tool.wait(60 * kS), std::optional<int>(0)) << tool.output();
  emu.signal(SIGTERM);
  EXPECT_EQ(emu.wait(30 * kS), std::optional<int>(0)) << emu.output();

  // Motor 2 is node 21: 50 % is 4096, then zero from the tool's closing zeros (not a timeout),
  // then nothing more to do when DISARMED arrives. The other ESCs never moved.
  const testing::CsvTable table = testing::CsvTable::read(trace.string());
  std::vector<std::string> node21, others;
  for (std::size_t row = 0; row < table.rows(); ++row) {
    const std::vector<std::string>& cells = table.row(row);
    // node_id,esc_index,output,reason: the line without its time
    const std::string rest = cells[1] + "," + cells[2] + "," + cells[3] + "," + cells[4];
    if (cells[1] == "21") {
      node21.push_back(rest);
    } else if (cells[4] != "start") {
      others.push_back(rest);
    }
  }
  EXPECT_TRUE(others.empty()) << others.front();
  ASSERT_EQ(node21.size(), 3U);
  EXPECT_EQ(node21[0], "21,1,0,start");
  EXPECT_EQ(node21[1], "21,1,4096,command");
  EXPECT_EQ(node21[2], "21,1,0,command");
}

}  // namespace
}  // namespace qrecover
