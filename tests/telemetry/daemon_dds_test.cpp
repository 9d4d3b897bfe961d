// qrecoverd's DDS telemetry end to end, on the loopback interface of the test VM: the daemon flies
// qrecover-emu's vehicle (ESCs on vcan, the ICM-42688-P through CUSE) into the wall at 2.0 m/s
// (tools/emulator/scenarios/wall_2p0.toml, held still while the daemon calibrates, arms and
// streams its hover setpoint), and two plain Cyclone DDS subscribers (telemetry_listener: the
// generated C types only) receive its topics, one from before the daemon starts, one that joins
// after the flight.
//
//  - state: every cycle from the first sample a subscriber got to its last is there, or its loss
//    is accounted for exactly: cycles the loop's ring dropped (State_.ring_dropped_cycles) and
//    whole samples missing from the batch numbering (each dds.state_batch cycles), which the
//    publisher's write failures and the subscriber's SAMPLE_LOST count must explain;
//  - event: both subscribers get every event the daemon logged, in order and numbered without a
//    gap (the late one from the transient-local history), among them the arming, the collision,
//    the recovery modes and the disarming;
//  - health: its counts agree with what the subscriber saw; info: the configuration's hash.
// And: with the daemon's DDS ports held by another process, the daemon starts and runs without
// telemetry (qrecoverctl status says so), and its telemetry comes up once they are free.
// Timing in the VM is poor: the test asserts accounting, never timing.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "tests/support/CsvTable.hpp"
#include "tests/support/ShippedFiles.hpp"
#include "tests/support/Subprocess.hpp"
#include "tests/support/VcanLink.hpp"
#include "tests/telemetry/PortSquatter.hpp"

namespace {

using namespace std::chrono_literals;
using qrecover::testing::CsvTable;
using qrecover::testing::runProgram;
using qrecover::testing::Subprocess;
using qrecover::testing::VcanLink;

constexpr long long kStateBatch = 10;

// key=value lines (the listener's files, qrecoverctl status).
std::map<std::string, std::string> readKeyValuesOf(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) {
      out[line.substr(0, eq)] = line.substr(eq + 1);
    }
  }
  return out;
}

std::map<std::string, std::string> readKeyValues(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return readKeyValuesOf(text.str());
}

long long number(const std::map<std::string, std::string>& values, const std::string& key) {
  const auto it = values.find(key);
  return it == values.end() ? -1 : std::stoll(it->second);
}

// FNV-1a 64 of the file, as docs/TELEMETRY.md defines Info_.config_hash.
std::string fnv1a64(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char c : bytes.str()) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;
  }
  char text[32];
  std::snprintf(text, sizeof text, "fnv1a64:%016llx", static_cast<unsigned long long>(hash));
  return text;
}

// The events the daemon logged on stderr ("qrecoverd: KIND ..."), by kind name, in order.
std::vector<std::string> loggedEventKinds(const std::string& log) {
  static const std::set<std::string> kKinds = {"state_changed",
                                               "command_accepted",
                                               "command_refused",
                                               "esc_stale",
                                               "esc_fresh",
                                               "esc_rebooted",
                                               "setpoint_timeout",
                                               "foreign_master",
                                               "overrun",
                                               "setpoint_stream_started",
                                               "imu_status_changed",
                                               "imu_fault",
                                               "mode_changed",
                                               "collision"};
  std::vector<std::string> kinds;
  std::istringstream in(log);
  std::string line;
  const std::string prefix = "qrecoverd: ";
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) != 0) {
      continue;
    }
    const std::string word =
        line.substr(prefix.size(), line.find(' ', prefix.size()) - prefix.size());
    if (kKinds.count(word) != 0) {
      kinds.push_back(word);
    }
  }
  return kinds;
}

struct StateAccount {
  long long first_cycle = 0;
  long long last_cycle = 0;
  long long cycles = 0;
  long long missing = 0;
  long long lost_batches = 0;
  long long ring_dropped_in_range = 0;
};

// Every cycle between the first and the last a subscriber received, accounted for.
StateAccount accountState(const CsvTable& state) {
  StateAccount a;
  const std::size_t seq_col = state.column("batch_seq");
  const std::size_t ring_col = state.column("ring_dropped_cycles");
  const std::size_t cycle_col = state.column("cycle");
  std::map<long long, std::vector<long long>> batches;  // batch_seq -> cycles
  std::map<long long, long long> ring;                  // batch_seq -> ring_dropped_cycles
  for (std::size_t r = 0; r < state.rows(); ++r) {
    batches[state.integer(r, seq_col)].push_back(state.integer(r, cycle_col));
    ring[state.integer(r, seq_col)] = state.integer(r, ring_col);
  }
  if (batches.empty()) {
    return a;
  }
  std::set<long long> cycles;
  for (const auto& [seq, list] : batches) {
    cycles.insert(list.begin(), list.end());
  }
  a.first_cycle = *cycles.begin();
  a.last_cycle = *cycles.rbegin();
  a.cycles = static_cast<long long>(cycles.size());
  a.missing = a.last_cycle - a.first_cycle + 1 - a.cycles;
  const long long first_seq = batches.begin()->first;
  const long long last_seq = batches.rbegin()->first;
  a.lost_batches = last_seq - first_seq + 1 - static_cast<long long>(batches.size());
  // The ring's drops from the first sample's first cycle to the last sample's: the difference of
  // the cumulative counts, plus the gaps inside the last sample (counted only by the next one).
  const std::vector<long long>& last = batches.rbegin()->second;
  long long inside_last = 0;
  for (std::size_t i = 1; i < last.size(); ++i) {
    inside_last += last[i] - last[i - 1] - 1;
  }
  a.ring_dropped_in_range = ring.rbegin()->second - ring.begin()->second + inside_last;
  return a;
}

TEST(DaemonDdsTelemetry, EveryCycleAndEveryEventOfACollisionRunReachPlainSubscribers) {
  if (!VcanLink::available() || !std::filesystem::exists("/dev/cuse")) {
    GTEST_SKIP() << "needs vcan and /dev/cuse: run in tools/vm-run";
  }
  VcanLink link("vcdds0");
  const auto dir =
      std::filesystem::temp_directory_path() / ("qrecover-dds-" + std::to_string(getpid()));
  const auto early_dir = dir / "early";
  const auto late_dir = dir / "late";
  std::filesystem::create_directories(early_dir);
  std::filesystem::create_directories(late_dir);
  const std::string config = (dir / "qrecoverd.toml").string();
  const std::string socket = (dir / "control.sock").string();
  const std::string domain = std::to_string(1 + getpid() % 200);
  {
    std::ofstream out(config);
    // Timeouts for the VM, whose stalls of a few hundred ms would otherwise fail the vehicle
    // safe before the hit (a stale ESC, a setpoint stream that seems to stop).
    out << "[can]\ninterface = \"vcdds0\"\n[esc]\nstatus_timeout_ms = 1000\n"
        << "[command]\nsocket_path = \"" << socket << "\"\ngroup = \"root\"\n"
        << "setpoint_timeout_ms = 1000\n"
        << qrecover::testing::shippedGuardTableToml() << "[imu]\nspi_device = \"/dev/spidev-qrdds-"
        << getpid() << "\"\n"
        << "gyro_calibration_s = 0.5\n"
        << "[dds]\ndomain_id = " << domain << "\ninterface = \"lo\"\nstate_batch = " << kStateBatch
        << "\n";
  }

  Subprocess early({TELEMETRY_LISTENER_PATH, "--domain", domain, "--interface", "lo", "--out",
                    early_dir.string()},
                   (dir / "early.log").string());
  ASSERT_TRUE(early.waitForOutput("listening", 20s)) << early.output();
  // Held still for 15 s (the daemon starts, calibrates, arms, streams), then released north at
  // 2.0 m/s into the wall 0.1 m ahead; the scenario ends 1.5 s later and the emulator with it.
  Subprocess emulator({QRECOVER_EMU_PATH, "--config", config, "--scenario",
                       QRECOVER_SCENARIOS "/wall_2p0.toml", "--hold", "15"},
                      (dir / "emu.log").string());
  ASSERT_TRUE(emulator.waitForOutput("ready on", 30s)) << emulator.output();
  Subprocess daemon({QRECOVERD_PATH, "--config", config}, (dir / "daemon.log").string());
  ASSERT_TRUE(daemon.waitForOutput("running on", 20s)) << daemon.output();
  ASSERT_TRUE(daemon.waitForOutput("imu_status_changed ready", 30s)) << daemon.output();
  // Arming also waits for the daemon to have listened to the bus for another master (1.1 s from
  // its start, docs/FAULTS.md), which the VM may not have done by the IMU's ready.
  qrecover::testing::RunResult arm;
  for (int attempt = 0; attempt < 50; ++attempt) {
    arm = runProgram({QRECOVERCTL_PATH, "--socket", socket, "arm"}, 10s);
    if (arm.status == 0 || arm.output.find("bus-listening") == std::string::npos) {
      break;
    }
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_EQ(arm.status, 0) << arm.output << daemon.output();
  // Level hover (nose east, as the scenario starts), 0.078 of full thrust = m g.
  Subprocess stream({QRECOVERCTL_PATH, "--socket", socket, "setpoint", "--yaw", "90", "--thrust",
                     "0.078", "--duration", "60"},
                    (dir / "stream.log").string());
  ASSERT_TRUE(daemon.waitForOutput("setpoint_stream_started", 10s)) << daemon.output();
  ASSERT_TRUE(emulator.wait(60s).has_value()) << emulator.output();
  stream.signal(SIGTERM);
  stream.wait(10s);
  const auto disarm = runProgram({QRECOVERCTL_PATH, "--socket", socket, "disarm"}, 10s);
  EXPECT_EQ(disarm.status, 0) << disarm.output;
  ASSERT_TRUE(daemon.waitForOutput("state_changed FAILSAFE -> DISARMED", 10s) ||
              daemon.waitForOutput("state_changed ARMED -> DISARMED", 1s))
      << daemon.output();

  // The late subscriber joins after the flight and must still get every event so far.
  Subprocess late({TELEMETRY_LISTENER_PATH, "--domain", domain, "--interface", "lo", "--out",
                   late_dir.string()},
                  (dir / "late.log").string());
  ASSERT_TRUE(late.waitForOutput("listening", 20s)) << late.output();
  ASSERT_TRUE(late.waitForOutput("info ", 20s)) << late.output();
  // Its copy of the history has arrived once the newest event so far is there.
  const std::size_t events_so_far = loggedEventKinds(daemon.output()).size();
  ASSERT_GT(events_so_far, 0U);
  EXPECT_TRUE(late.waitForOutput("event " + std::to_string(events_so_far - 1) + " ", 30s))
      << late.output();
  std::this_thread::sleep_for(2s);  // some cycles for the late subscriber's own state account

  daemon.signal(SIGTERM);
  ASSERT_EQ(daemon.wait(30s), 0) << daemon.output();
  std::this_thread::sleep_for(500ms);  // the daemon waited for the acknowledgements
  early.signal(SIGTERM);
  late.signal(SIGTERM);
  ASSERT_EQ(early.wait(20s), 0) << early.output();
  ASSERT_EQ(late.wait(20s), 0) << late.output();

  const std::string daemon_log = daemon.output();
  std::smatch stopped;
  if (std::regex_search(daemon_log, stopped, std::regex("stopped after [^\n]*"))) {
    std::printf("daemon: %s\n", stopped.str().c_str());
  }
  const std::vector<std::string> logged = loggedEventKinds(daemon_log);
  const auto health = readKeyValues(early_dir / "health.txt");
  const auto early_summary = readKeyValues(early_dir / "summary.txt");
  const auto late_summary = readKeyValues(late_dir / "summary.txt");
  std::printf(
      "daemon: %lld cycles, %zu events; ring dropped %lld records (%lld cycles, %lld "
      "events); state samples written %lld, write failures %lld\n",
      number(health, "cycles_received"), logged.size(), number(health, "ring_dropped_records"),
      number(health, "ring_dropped_cycles"), number(health, "ring_dropped_events"),
      number(health, "state_samples_written"), number(health, "state_write_failures"));
  std::printf(
      "loop in the VM: period mean %lld ns, lateness p99 bin %lld ns, max %lld ns, late "
      "wake-ups %lld, missed periods %lld\n",
      number(health, "period_mean_ns"), number(health, "lateness_p99_ns"),
      number(health, "lateness_max_ns_run"), number(health, "late_wakeups"),
      number(health, "missed_periods"));

  // health: the publisher's own accounting closes.
  ASSERT_GT(number(health, "cycle"), 1000);
  // Cycles are numbered from 0.
  EXPECT_EQ(number(health, "cycles_received") + number(health, "ring_dropped_cycles"),
            number(health, "cycle") + 1);
  EXPECT_EQ(number(health, "lateness_histogram_total"), number(health, "cycles_received"));
  EXPECT_EQ(number(health, "events_received"), static_cast<long long>(logged.size()));
  EXPECT_EQ(number(health, "event_write_failures"), 0);

  // state, for each subscriber.
  for (const auto& [name, out_dir, summary] : {std::tuple{"early", early_dir, early_summary},
                                               std::tuple{"late", late_dir, late_summary}}) {
    const StateAccount a = accountState(CsvTable::read((out_dir / "state.csv").string()));
    const long long lost_reported =
        number(health, "state_write_failures") + number(summary, "state_lost");
    std::printf(
        "%s subscriber: cycles %lld..%lld, received %lld, missing %lld = ring %lld + "
        "%lld lost samples x %lld (write failures + SAMPLE_LOST: %lld)\n",
        name, a.first_cycle, a.last_cycle, a.cycles, a.missing, a.ring_dropped_in_range,
        a.lost_batches, kStateBatch, lost_reported);
    ASSERT_GT(a.cycles, 500) << name;
    EXPECT_EQ(a.missing, a.ring_dropped_in_range + a.lost_batches * kStateBatch) << name;
    EXPECT_LE(a.lost_batches, lost_reported) << name << ": samples lost without a count";
  }
  // The early subscriber was there before the first cycle: it has the run to its last cycle.
  const StateAccount early_state = accountState(CsvTable::read((early_dir / "state.csv").string()));
  EXPECT_EQ(early_state.last_cycle, number(health, "cycle"));

  // events: both subscribers have every event the daemon logged, numbered 0..n-1, in order.
  for (const auto& out_dir : {early_dir, late_dir}) {
    const CsvTable events = CsvTable::read((out_dir / "events.csv").string());
    ASSERT_EQ(events.rows(), logged.size()) << out_dir;
    for (std::size_t r = 0; r < events.rows(); ++r) {
      EXPECT_EQ(events.integer(r, events.column("seq")), static_cast<long long>(r)) << out_dir;
      EXPECT_EQ(events.text(r, events.column("kind_name")), logged[r]) << out_dir << " " << r;
    }
  }
  const CsvTable events = CsvTable::read((late_dir / "events.csv").string());
  std::map<std::string, int> kinds;
  std::vector<std::string> modes;
  for (std::size_t r = 0; r < events.rows(); ++r) {
    ++kinds[events.text(r, events.column("kind_name"))];
    if (events.text(r, events.column("kind_name")) == "mode_changed") {
      modes.push_back(events.text(r, events.column("mode_to")));
    }
  }
  std::printf("events:");
  for (const auto& [kind, count] : kinds) {
    std::printf(" %s %d", kind.c_str(), count);
  }
  std::printf("; modes entered:");
  for (const auto& m : modes) {
    std::printf(" %s", m.c_str());
  }
  std::printf("\n");
  EXPECT_GE(kinds["state_changed"], 2);  // armed, ..., disarmed
  EXPECT_GE(kinds["command_accepted"], 2);
  EXPECT_GE(kinds["imu_status_changed"], 1);
  EXPECT_GE(kinds["collision"], 1) << emulator.output();
  EXPECT_GE(kinds["mode_changed"], 2) << emulator.output();

  // info: this run's configuration, and a clock mapping.
  for (const auto& out_dir : {early_dir, late_dir}) {
    const auto info = readKeyValues(out_dir / "info.txt");
    EXPECT_EQ(info.count("software_version"), 1U) << out_dir;
    EXPECT_EQ(info.at("config_hash"), fnv1a64(config)) << out_dir;
    EXPECT_EQ(info.at("config_path"), config);
    EXPECT_EQ(number(info, "state_batch"), kStateBatch);
    EXPECT_GT(number(info, "realtime_ns"), number(info, "monotonic_ns"));
  }
  std::filesystem::remove_all(dir);
}

TEST(DaemonDdsTelemetry, TheDaemonRunsWhileItsDdsPortIsHeldAndPublishesOnceItIsFree) {
  if (!VcanLink::available() || !std::filesystem::exists("/dev/cuse")) {
    GTEST_SKIP() << "needs vcan and /dev/cuse: run in tools/vm-run";
  }
  VcanLink link("vcdds1");
  const auto dir =
      std::filesystem::temp_directory_path() / ("qrecover-dds-held-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir / "listener");
  const std::string config = (dir / "qrecoverd.toml").string();
  const std::string socket = (dir / "control.sock").string();
  const int domain = 1 + static_cast<int>(getpid() % 200);
  {
    std::ofstream out(config);
    out << "[can]\ninterface = \"vcdds1\"\n[esc]\nstatus_timeout_ms = 1000\n"
        << "[command]\nsocket_path = \"" << socket << "\"\ngroup = \"root\"\n"
        << qrecover::testing::shippedGuardTableToml() << "[imu]\nspi_device = \"/dev/spidev-qrheld-"
        << getpid() << "\"\n"
        << "[dds]\ndomain_id = " << domain << "\ninterface = \"lo\"\n";
  }
  // Another (root) process holds the daemon's discovery and data ports: 410 + 2 domain, + 1.
  qrecover::testing::PortSquatter squatter({410 + 2 * domain, 411 + 2 * domain});
  ASSERT_EQ(squatter.held(), 2U);
  Subprocess emulator(
      {QRECOVER_EMU_PATH, "--config", config, "--scenario", QRECOVER_SCENARIOS "/hover.toml"},
      (dir / "emu.log").string());
  ASSERT_TRUE(emulator.waitForOutput("ready on", 30s)) << emulator.output();
  Subprocess daemon({QRECOVERD_PATH, "--config", config}, (dir / "daemon.log").string());
  ASSERT_TRUE(daemon.waitForOutput("running on", 20s)) << daemon.output();
  ASSERT_TRUE(daemon.waitForOutput("cannot start DDS telemetry", 20s)) << daemon.output();
  // qrecoverctl prints the status one key=value a line.
  const auto status = [&] {
    return readKeyValuesOf(
        runProgram({QRECOVERCTL_PATH, "--socket", socket, "status"}, 10s).output);
  };
  auto values = status();
  EXPECT_EQ(values["telemetry"], "down");
  const long long cycle_before = number(values, "cycle");
  std::this_thread::sleep_for(1s);
  EXPECT_GT(number(status(), "cycle"), cycle_before) << "the loop runs on";

  squatter.release();
  ASSERT_TRUE(daemon.waitForOutput("DDS telemetry up after", 30s)) << daemon.output();
  EXPECT_EQ(status()["telemetry"], "up");
  Subprocess listener({TELEMETRY_LISTENER_PATH, "--domain", std::to_string(domain), "--interface",
                       "lo", "--out", (dir / "listener").string()},
                      (dir / "listener.log").string());
  EXPECT_TRUE(listener.waitForOutput("info ", 30s)) << listener.output();
  listener.signal(SIGTERM);
  listener.wait(20s);
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait(30s), 0) << daemon.output();
  emulator.signal(SIGTERM);
  emulator.wait(20s);
  std::filesystem::remove_all(dir);
}

}  // namespace
