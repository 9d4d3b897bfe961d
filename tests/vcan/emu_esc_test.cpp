// qrecover-emu on a vcan interface, run as the daemon would meet it: a master (EscLink over
// SocketCanTransport) arms the four emulated ESCs, commands them and sees the reported speed
// approach the command; then it falls silent, and the emulator's trace shows every output
// forced to zero about 250 ms after the last command (AM32's timeout).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "can/SocketCanTransport.hpp"
#include "can/esc/EscLink.hpp"
#include "can/esc/EscLinkFromConfig.hpp"
#include "config/ConfigLoader.hpp"
#include "tests/support/CsvTable.hpp"
#include "tests/support/EscTrace.hpp"
#include "tests/support/VcanLink.hpp"
#include "tests/vcan/emu_process.hpp"

namespace qrecover {
namespace {

using testing::ChildProcess;
using testing::CsvTable;
using testing::EscTraceLine;
using testing::monotonicNs;
using testing::readEscTrace;
using testing::ScratchDir;
using testing::VcanLink;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000 * kMs;
constexpr std::int64_t kCommandPeriodNs = 2'500'000;  // 400 Hz, as PX4 at most

// The trace CSV by node id, in file order.
std::map<int, std::vector<EscTraceLine>> readTrace(const std::filesystem::path& path) {
  EXPECT_EQ(CsvTable::read(path.string()).header(),
            (std::vector<std::string>{"time_ns", "node_id", "esc_index", "output", "reason"}));
  std::map<int, std::vector<EscTraceLine>> by_node;
  for (EscTraceLine& line : readEscTrace(path.string())) {
    by_node[line.node].push_back(std::move(line));
  }
  return by_node;
}

class Master {
 public:
  Master(can::SocketCanTransport& transport, const can::EscLinkConfig& config)
      : link(transport, config) {}

  // Runs the master's loop at 400 Hz until `done` or `timeout_ns`: RawCommand `commands`
  // (unless silent) and ArmingStatus at 2 Hz; true if `done` became true.
  template <typename Done>
  bool runUntil(const std::array<std::int16_t, 4>* commands, Done done, std::int64_t timeout_ns) {
    const std::int64_t deadline = monotonicNs() + timeout_ns;
    while (monotonicNs() < deadline) {
      const std::int64_t now = monotonicNs();
      if (commands != nullptr) {
        if (now >= next_arming_ns_) {
          link.sendArmingStatus(true);
          next_arming_ns_ = now + 500 * kMs;
        }
        last_command_ns = monotonicNs();  // the frame cannot arrive earlier than this
        link.sendRawCommand(*commands);
      }
      link.poll(monotonicNs());
      if (done()) {
        return true;
      }
      testing::sleepNs(kCommandPeriodNs);
    }
    return false;
  }

  can::EscLink link;
  std::int64_t last_command_ns = 0;

 private:
  std::int64_t next_arming_ns_ = 0;
};

TEST(EmuVcan, EscsSpinUpOnCommandAndStopAbout250MsAfterTheLastOne) {
  if (!VcanLink::available()) {
    GTEST_SKIP() << "this kernel cannot create vcan interfaces: run in tools/vm-run";
  }
  VcanLink vcan("qremu0");
  ScratchDir scratch;
  const std::filesystem::path trace = scratch.path() / "trace.csv";
  ChildProcess emu({QRECOVER_EMU_PATH, "--config", QRECOVER_SHIPPED_CONFIG, "--interface",
                    vcan.name(), "--trace", trace.string(), "--no-imu"});
  ASSERT_TRUE(emu.started());
  ASSERT_TRUE(emu.waitForOutput("qrecover-emu: ready on qremu0", 30 * kS)) << emu.output();

  const config::LoadResult loaded = config::loadFile(QRECOVER_SHIPPED_CONFIG);
  ASSERT_TRUE(loaded.ok());
  std::string error;
  std::optional<can::SocketCanTransport> transport =
      can::SocketCanTransport::open(vcan.name(), {}, &error);
  ASSERT_TRUE(transport.has_value()) << error;
  Master master(*transport, can::escLinkConfigFrom(*loaded.config));
  auto all = [&](auto predicate) {
    for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
      if (!predicate(master.link.report(motor))) {
        return false;
      }
    }
    return true;
  };

  // The ESCs report before anyone commands them.
  ASSERT_TRUE(master.runUntil(
      nullptr, [&] { return all([](const can::EscReport& r) { return r.node_status_seen; }); },
      20 * kS));

  // Armed, the zero command, then 4000 of 8191: 30000 rpm * 4000 / 8191 = 14650 rpm at the
  // motors' nominal 16 V, scaled by the battery voltage the ESC reports (the plant's motors: a
  // full 4S pack at 16.8 V turns them 5 % faster).
  const std::array<std::int16_t, 4> zero{0, 0, 0, 0};
  const std::array<std::int16_t, 4> spin{4000, 4000, 4000, 4000};
  master.runUntil(
      &zero, [] { return false; }, 100 * kMs);  // 100 ms of zeros
  const bool spun_up = master.runUntil(
      &spin,
      [&] {
        return all([](const can::EscReport& r) {
          const double expected = 30000.0 * 4000.0 / 8191.0 * double{r.voltage_v} / 16.0;
          return r.voltage_v > 14.0F && std::abs(r.rpm - expected) < 0.02 * expected;
        });
      },
      30 * kS);
  EXPECT_TRUE(spun_up) << "rpm " << master.link.report(0).rpm << " " << master.link.report(1).rpm
                       << " " << master.link.report(2).rpm << " " << master.link.report(3).rpm;
  const std::int64_t last_command_ns = master.last_command_ns;

  // The master falls silent; the ESCs report the motors running down.
  EXPECT_TRUE(master.runUntil(
      nullptr, [&] { return all([](const can::EscReport& r) { return r.rpm < 100; }); }, 30 * kS));
  EXPECT_EQ(master.link.counters().foreign_raw_commands, 0U);
  EXPECT_EQ(master.link.counters().unknown_node_frames, 0U);
  EXPECT_EQ(master.link.counters().esc_index_mismatches, 0U);

  emu.signal(SIGTERM);
  const std::optional<int> status = emu.wait(30 * kS);
  ASSERT_TRUE(status.has_value()) << emu.output();
  EXPECT_EQ(*status, 0) << emu.output();
  EXPECT_NE(emu.output().find("qrecover-emu: summary:"), std::string::npos) << emu.output();

  const auto by_node = readTrace(trace);
  for (const int node : loaded.config->esc.node_ids) {
    SCOPED_TRACE("ESC node " + std::to_string(node));
    ASSERT_TRUE(by_node.contains(node));
    const std::vector<EscTraceLine>& lines = by_node.at(node);
    ASSERT_GE(lines.size(), 3U);
    EXPECT_EQ(lines.front().reason, "start");
    bool spun = false;
    for (const EscTraceLine& line : lines) {
      spun = spun || (line.reason == "command" && line.output == 4000);
    }
    EXPECT_TRUE(spun);
    const EscTraceLine& stop = lines.back();
    EXPECT_EQ(stop.reason, "timeout");
    EXPECT_EQ(stop.output, 0);
    // No earlier than 250 ms after the last command was sent (a few ms of slack for the
    // kernel-stamp-to-monotonic conversion); the upper bound only says "not much later": the
    // VM's scheduling sets it, not the emulator.
    const std::int64_t after_ns = stop.time_ns - last_command_ns;
    EXPECT_GE(after_ns, 245 * kMs);
    EXPECT_LT(after_ns, 250 * kMs + 2 * kS);
    std::printf("ESC node %d: output zero %.1f ms after the last command\n", node,
                static_cast<double>(after_ns) / 1e6);
  }
}

}  // namespace
}  // namespace qrecover
