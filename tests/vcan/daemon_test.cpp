// qrecoverd end to end on vcan, as a flight-test team would run it on the
// bench: the emulated ESCs (qrecover-emu), the daemon, qrecoverctl, and a
// lossless capture of the bus with kernel timestamps. Asserts behaviour and
// exact accounting; timing in the VM is poor, so no latency is judged here.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "can/dronecan/ArmingStatus.hpp"
#include "can/dronecan/NodeStatus.hpp"
#include "can/dronecan/RawCommand.hpp"
#include "tests/support/BusCapture.hpp"
#include "tests/support/DaemonBinary.hpp"
#include "tests/support/EscTrace.hpp"
#include "tests/support/ShippedFiles.hpp"
#include "tests/support/Subprocess.hpp"
#include "tests/support/VcanLink.hpp"

namespace {

using namespace std::chrono_literals;
using qrecover::can::CanFrame;
using qrecover::testing::BusCapture;
using qrecover::testing::dataTypeOf;
using qrecover::testing::runProgram;
using qrecover::testing::sourceNodeOf;
using qrecover::testing::Subprocess;
using qrecover::testing::VcanLink;

constexpr std::uint8_t kDaemonNode = 10;  // can.node_id of the shipped config
constexpr std::int64_t kPeriodNs = 1'000'000;
constexpr std::uint16_t kRawCommand = qrecover::dronecan::RawCommand::kDataTypeId;
constexpr std::uint16_t kArmingStatus = qrecover::dronecan::ArmingStatus::kDataTypeId;
constexpr std::uint16_t kNodeStatus = qrecover::dronecan::NodeStatus::kDataTypeId;

struct DaemonCounters {
  std::uint64_t cycles = 0, late = 0, missed = 0, missed_before_last = 0;
  std::uint64_t silent = 0;  ///< cycles it listened for another master, sending nothing
  std::int64_t first_deadline_ns = 0, last_lateness_ns = 0, last_send_offset_ns = 0;
  std::int64_t max_lateness_ns = 0;  ///< the latest any cycle woke
};

// The daemon's closing line: "stopped after N cycles: late wake-ups L, missed periods M, ..."
DaemonCounters parseCounters(const std::string& log) {
  std::smatch m;
  DaemonCounters c;
  const std::regex line(
      "stopped after ([0-9]+) cycles: late wake-ups ([0-9]+), missed periods ([0-9]+) \\(([0-9]+) "
      "before the last cycle\\)");
  if (std::regex_search(log, m, line)) {
    c.cycles = std::stoull(m[1]);
    c.late = std::stoull(m[2]);
    c.missed = std::stoull(m[3]);
    c.missed_before_last = std::stoull(m[4]);
  }
  const std::regex schedule(
      "first deadline ([0-9]+) ns, lateness last (-?[0-9]+) ns, send offset last (-?[0-9]+) ns");
  if (std::regex_search(log, m, schedule)) {
    c.first_deadline_ns = std::stoll(m[1]);
    c.last_lateness_ns = std::stoll(m[2]);
    c.last_send_offset_ns = std::stoll(m[3]);
  }
  if (std::regex_search(log, m, std::regex("send offset last -?[0-9]+ ns, max ([0-9]+) ns"))) {
    c.max_lateness_ns = std::stoll(m[1]);
  }
  if (std::regex_search(log, m, std::regex("silent while listening ([0-9]+) cycles"))) {
    c.silent = std::stoull(m[1]);
  }
  return c;
}

std::vector<CanFrame> fromDaemon(const std::vector<CanFrame>& frames, std::uint16_t type) {
  std::vector<CanFrame> out;
  for (const CanFrame& f : frames) {
    if (sourceNodeOf(f) == kDaemonNode && dataTypeOf(f) == type) {
      out.push_back(f);
    }
  }
  return out;
}

std::vector<double> intervalsS(const std::vector<CanFrame>& frames) {
  std::vector<double> intervals;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    intervals.push_back(static_cast<double>(frames[i].timestamp_ns - frames[i - 1].timestamp_ns) *
                        1e-9);
  }
  return intervals;
}
double maxIntervalS(const std::vector<CanFrame>& frames) {
  const auto intervals = intervalsS(frames);
  return intervals.empty() ? 1e9 : *std::max_element(intervals.begin(), intervals.end());
}
bool allZero(const CanFrame& raw_command) {
  // Four int14 commands fill the 7 payload bytes; the tail byte follows.
  return std::all_of(raw_command.data.begin(), raw_command.data.begin() + raw_command.dlc - 1,
                     [](std::uint8_t b) { return b == 0; });
}

class DaemonOnVcan : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!VcanLink::available()) {
      GTEST_SKIP() << "needs vcan: run in tools/vm-run";
    }
    link_ = std::make_unique<VcanLink>(interface_);
    dir_ = std::filesystem::temp_directory_path() /
           ("qrecover-daemon-test-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    config_ = (dir_ / "qrecoverd.toml").string();
    socket_ = (dir_ / "control.sock").string();
    std::ofstream(config_)
        << "[can]\ninterface = \"" << interface_ << "\"\n"
        << "[esc]\n# The VM's timing is poor: a status may come late.\nstatus_timeout_ms = 500\n"
        << "[command]\nsocket_path = \"" << socket_ << "\"\ngroup = \"root\"\n"
        << qrecover::testing::shippedGuardTableToml() << "[imu]\nspi_device = \"/dev/spidev-qrd-"
        << getpid() << "\"\n"
        << "gyro_calibration_s = 0.3\n";
  }

  void TearDown() override {
    daemon_.reset();
    emulator_.reset();
    link_.reset();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  void startEmulator() {
    trace_ = (dir_ / "emu-trace.csv").string();
    emulator_ = std::make_unique<Subprocess>(
        std::vector<std::string>{QRECOVER_EMU_PATH, "--config", config_, "--trace", trace_},
        (dir_ / "emu.log").string());
    ASSERT_TRUE(emulator_->waitForOutput("ready on", 20s)) << emulator_->output();
  }

  void startDaemon(std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{qrecover::testing::daemonBinaryFor(extra), "--config", config_};
    argv.insert(argv.end(), extra.begin(), extra.end());
    daemon_ = std::make_unique<Subprocess>(argv, (dir_ / "daemon.log").string());
    ASSERT_TRUE(daemon_->waitForOutput("running on", 20s)) << daemon_->output();
  }

  qrecover::testing::RunResult ctl(const std::string& verb) {
    return runProgram({QRECOVERCTL_PATH, "--socket", socket_, verb}, 10s);
  }

  // Arming needs the IMU ready (gyro bias measured) and every ESC fresh (their first esc.Status
  // arrived). A deadline, not a count of tries: on a loaded host the emulated VM takes far longer,
  // and an arm whose reply came too late for qrecoverctl may have gone through ("already armed").
  void armWhenEscsFresh() {
    qrecover::testing::RunResult r;
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    do {
      r = ctl("arm");
      if (r.status == 0 || r.output.find("already armed") != std::string::npos) {
        return;
      }
      std::this_thread::sleep_for(200ms);
    } while (std::chrono::steady_clock::now() < deadline);
    FAIL() << "arm never accepted: " << r.output;
  }

  const std::string interface_ = "vcdaemon0";
  std::unique_ptr<VcanLink> link_;
  std::filesystem::path dir_;
  std::string config_, socket_, trace_;
  std::unique_ptr<Subprocess> emulator_, daemon_;
};

TEST_F(DaemonOnVcan, OneRawCommandPerCycleArmDisarmKillAndCleanShutdown) {
  QRECOVER_REQUIRE_TEST_HOOKS();
  startEmulator();
  BusCapture capture(interface_);
  // A 40 ms stall at cycle 1500 makes the missed-period accounting matter.
  startDaemon({"--test-only-stall-at-cycle", "1500", "--test-only-stall-ms", "40"});

  armWhenEscsFresh();
  std::this_thread::sleep_for(1s);
  const auto status = ctl("status");
  EXPECT_EQ(status.status, 0) << status.output;
  EXPECT_NE(status.output.find("state=armed"), std::string::npos) << status.output;
  EXPECT_EQ(ctl("arm").status, 1) << "arming twice must be refused";
  // The ESCs report the commanded speed: idle is round(0.06 * 8191) = 491, which qrecover-emu's
  // motors turn into 491 / 8191 of their 30000 rpm at the nominal 16 V, scaled by the battery's
  // voltage (a full 4S pack: up to 16.8 V, 5 % faster).
  std::smatch rpm;
  ASSERT_TRUE(
      std::regex_search(status.output, rpm, std::regex("rpm=([0-9]+),([0-9]+),([0-9]+),([0-9]+)")))
      << status.output;
  for (int motor = 1; motor <= 4; ++motor) {
    const double nominal = 491.0 / 8191.0 * 30000.0;
    const double reported = std::stod(rpm[static_cast<std::size_t>(motor)]);
    EXPECT_GT(reported, 0.97 * nominal) << "motor " << motor;
    EXPECT_LT(reported, 1.06 * nominal) << "motor " << motor;
  }
  // The bench tool refuses to run beside the daemon, which sends RawCommand.
  const auto bench =
      runProgram({QRECOVER_ESC_PATH, "--config", config_, "raw", "0", "0", "0", "0"}, 20s);
  EXPECT_EQ(bench.status, 3) << bench.output;

  const auto killed = ctl("kill");
  EXPECT_EQ(killed.status, 0) << killed.output;
  const auto rearm = ctl("arm");
  EXPECT_EQ(rearm.status, 1) << rearm.output;
  EXPECT_NE(rearm.output.find("kill"), std::string::npos) << rearm.output;
  EXPECT_EQ(ctl("disarm").status, 0);
  armWhenEscsFresh();
  std::this_thread::sleep_for(500ms);
  // The run must go past the stall at cycle 1500; how long that takes depends on the VM's speed
  // (its loop, reading the IMU through CUSE, makes a few hundred cycles a second), so wait for
  // the cycle count, not for a time.
  for (int waited = 0; waited < 150; ++waited) {
    std::smatch cycle;
    const std::string line = ctl("status").output;
    if (std::regex_search(line, cycle, std::regex("cycle=([0-9]+)")) &&
        std::stoull(cycle[1]) > 1700U) {
      break;
    }
    std::this_thread::sleep_for(200ms);
  }

  daemon_->signal(SIGTERM);
  const auto exit_status = daemon_->wait(10s);
  std::this_thread::sleep_for(100ms);
  capture.stop();
  ASSERT_TRUE(exit_status.has_value()) << "qrecoverd did not stop on SIGTERM";
  EXPECT_EQ(*exit_status, 0) << daemon_->output();
  ASSERT_EQ(capture.drops(), 0U) << "the capture lost frames: its accounting would be void";

  const DaemonCounters counters = parseCounters(daemon_->output());
  ASSERT_GT(counters.cycles, 1600U) << "past the stall at cycle 1500\n" << daemon_->output();
  EXPECT_GE(counters.missed, 30U) << "the 40 ms stall must show as missed periods";
  const std::vector<CanFrame> frames = capture.frames();
  const auto raw = fromDaemon(frames, kRawCommand);
  const auto arming = fromDaemon(frames, kArmingStatus);
  const auto node_status = fromDaemon(frames, kNodeStatus);

  // One RawCommand per cycle once it talks, plus the one zero command of the shutdown: first it
  // listened for another master (1.1 s), sending nothing, not even a broadcast.
  EXPECT_GT(counters.silent, 0U) << daemon_->output();
  EXPECT_EQ(raw.size(), counters.cycles - counters.silent + 1);
  // The last cycle's command went out between that cycle's start, (cycles - 1 + the periods
  // missed before it) periods plus its lateness after the first deadline, and the daemon's clock
  // read just after the write returned (its send offset). Both ends are the daemon's own
  // accounting, so a slow or preempted VM moves them with the frame: the only slack is one period
  // for the kernel's stamping. The capture's kernel timestamps are the judge; the first frame is
  // not used as the origin because in the VM the first cycle runs cold code (TCG translates it)
  // and sends late.
  ASSERT_GE(raw.size(), 3U);
  ASSERT_GT(counters.first_deadline_ns, 0) << daemon_->output();
  EXPECT_GE(raw.front().timestamp_ns, counters.first_deadline_ns);
  const std::int64_t span_ns = raw[raw.size() - 2].timestamp_ns - counters.first_deadline_ns;
  const std::int64_t cycle_start_ns =
      static_cast<std::int64_t>(counters.cycles - 1 + counters.missed_before_last) * kPeriodNs +
      counters.last_lateness_ns;
  const auto first_intervals_us = [&] {
    std::string text;
    for (std::size_t i = 1; i < std::min<std::size_t>(raw.size(), 30); ++i) {
      text += " " + std::to_string((raw[i].timestamp_ns - raw[i - 1].timestamp_ns) / 1000);
    }
    return text;
  };
  EXPECT_GE(span_ns, cycle_start_ns - kPeriodNs)
      << "cycles " << counters.cycles << " missed " << counters.missed_before_last
      << "; first intervals [us]:" << first_intervals_us();
  EXPECT_LE(span_ns, cycle_start_ns + counters.last_send_offset_ns + kPeriodNs)
      << "cycles " << counters.cycles << " missed " << counters.missed_before_last
      << "; first intervals [us]:" << first_intervals_us();

  // ArmingStatus at 2 Hz and NodeStatus at 1 Hz, scheduled by time: no gap longer than the
  // period plus the latest any cycle woke (the daemon's own accounting of the VM's jitter) and a
  // loop period, and the counts of a run this long. A state change sends ArmingStatus (and a
  // health change NodeStatus) at once, in between.
  ASSERT_FALSE(node_status.empty());
  EXPECT_GE(arming.front().timestamp_ns, raw.front().timestamp_ns);
  EXPECT_GE(node_status.front().timestamp_ns, raw.front().timestamp_ns);
  const double span_s =
      static_cast<double>(raw[raw.size() - 2].timestamp_ns - raw.front().timestamp_ns) * 1e-9;
  const double jitter_s = static_cast<double>(counters.max_lateness_ns + kPeriodNs) * 1e-9;
  EXPECT_LE(maxIntervalS(arming), 0.5 + jitter_s);
  EXPECT_LE(maxIntervalS(node_status), 1.0 + jitter_s);
  EXPECT_GE(static_cast<double>(arming.size()), 2.0 * span_s - 1.0);
  EXPECT_LE(static_cast<double>(arming.size()), 2.0 * span_s + 6.0);
  EXPECT_GE(static_cast<double>(node_status.size()), span_s - 1.0);
  EXPECT_LE(static_cast<double>(node_status.size()), span_s + 2.0);

  // Shutdown: the last RawCommand is all zeros, and the last frame of all is
  // ArmingStatus DISARMED after it.
  EXPECT_TRUE(allZero(raw.back()));
  ASSERT_FALSE(arming.empty());
  EXPECT_EQ(arming.back().data[0], 0) << "last ArmingStatus must be DISARMED";
  EXPECT_GT(arming.back().timestamp_ns, raw.back().timestamp_ns);
  // While armed the command was not zero (idle), so the ESCs were commanded.
  EXPECT_TRUE(std::any_of(raw.begin(), raw.end(), [](const CanFrame& f) { return !allZero(f); }));
}

// The end of a stop on the bus: the daemon was spinning the motors, its last RawCommand is all
// zeros and its last ArmingStatus, after it, DISARMED.
void expectZerosThenDisarmed(const std::vector<CanFrame>& frames) {
  const auto raw = fromDaemon(frames, kRawCommand);
  const auto arming = fromDaemon(frames, kArmingStatus);
  ASSERT_GT(raw.size(), 10U);
  ASSERT_FALSE(arming.empty());
  EXPECT_FALSE(allZero(raw.front())) << "armed at idle until the signal";
  EXPECT_TRUE(allZero(raw.back())) << "the last RawCommand is all zeros";
  EXPECT_NE(arming.back().data[0], qrecover::dronecan::ArmingStatus::kStatusFullyArmed)
      << "the last ArmingStatus is DISARMED";
  EXPECT_GT(arming.back().timestamp_ns, raw.back().timestamp_ns) << "DISARMED after the zeros";
}

// SIGHUP (a closed terminal, `kill -HUP`) stops the daemon as SIGTERM does, not by the default
// action that kills it with the motors turning until the ESCs time out.
TEST_F(DaemonOnVcan, SighupStopsItWithZerosThenDisarmed) {
  startEmulator();
  startDaemon();
  armWhenEscsFresh();
  BusCapture capture(interface_);
  std::this_thread::sleep_for(500ms);
  daemon_->signal(SIGHUP);
  const auto exit_status = daemon_->wait(10s);
  std::this_thread::sleep_for(100ms);
  capture.stop();
  ASSERT_TRUE(exit_status.has_value()) << "qrecoverd did not stop on SIGHUP";
  EXPECT_EQ(*exit_status, 0) << daemon_->output();
  EXPECT_NE(daemon_->output().find("stopping on SIGHUP"), std::string::npos) << daemon_->output();
  ASSERT_EQ(capture.drops(), 0U);
  expectZerosThenDisarmed(capture.frames());
}

// Its stderr a pipe whose reader went away (a terminal closed, `qrecoverd | head`): the next log
// line's write fails with EPIPE instead of killing the daemon by SIGPIPE.
TEST_F(DaemonOnVcan, AWriteToAClosedPipeDoesNotKillIt) {
  startEmulator();
  int out[2];
  ASSERT_EQ(::pipe(out), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(out[1], STDERR_FILENO);
    ::close(out[0]);
    ::close(out[1]);
    ::execl(QRECOVERD_PATH, QRECOVERD_PATH, "--config", config_.c_str(), nullptr);
    ::_exit(127);
  }
  ::close(out[1]);
  std::string seen;
  std::array<char, 512> chunk{};
  while (seen.find("running on") == std::string::npos) {
    const ssize_t n = ::read(out[0], chunk.data(), chunk.size());
    ASSERT_GT(n, 0) << seen;
    seen.append(chunk.data(), static_cast<std::size_t>(n));
  }
  ::close(out[0]);     // every later line of the daemon goes into a pipe nobody reads
  armWhenEscsFresh();  // its state_changed line is written to stderr
  BusCapture capture(interface_);
  std::this_thread::sleep_for(500ms);
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0)
      << "qrecoverd died: " << (WIFSIGNALED(status) ? strsignal(WTERMSIG(status)) : "exited");
  ::kill(pid, SIGTERM);
  std::optional<int> exit_status;
  for (int waited = 0; waited < 100 && !exit_status; ++waited) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    } else {
      std::this_thread::sleep_for(100ms);
    }
  }
  if (!exit_status) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  capture.stop();
  ASSERT_TRUE(exit_status.has_value()) << "qrecoverd did not stop on SIGTERM";
  EXPECT_EQ(*exit_status, 0);
  expectZerosThenDisarmed(capture.frames());
}

// The daemon killed while it spins the motors: every ESC stops on its own command timeout. The VM's
// timing is poor, so the test waits for the condition (all four stopped) instead of sleeping a
// fixed time, and checks the cause and the order, not how long it took: the timeout's value is
// tested in process on a manual clock (tests/emulator/EmulatedEscTest.cpp, the 250 ms test).
TEST_F(DaemonOnVcan, EscsStopOnTheirOwnTimeoutWhenTheDaemonDies) {
  startEmulator();
  startDaemon();
  armWhenEscsFresh();
  std::this_thread::sleep_for(1s);
  BusCapture capture(interface_);
  std::this_thread::sleep_for(300ms);
  daemon_->signal(SIGKILL);
  daemon_->wait(5s);
  // Per ESC node, every change of its output in the trace.
  const auto changes_by_esc = [&] {
    std::map<int, std::vector<qrecover::testing::EscTraceLine>> after;
    for (const auto& line : qrecover::testing::readEscTrace(trace_)) {
      after[line.node].push_back(line);
    }
    return after;
  };
  const auto all_stopped = [&] {
    const auto after = changes_by_esc();
    return after.size() == 4U && std::all_of(after.begin(), after.end(), [](const auto& esc) {
             return esc.second.back().output == 0;
           });
  };
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!all_stopped() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
  }
  capture.stop();
  const auto raw = fromDaemon(capture.frames(), kRawCommand);
  ASSERT_FALSE(raw.empty());
  const std::int64_t last_command_ns = raw.back().timestamp_ns;
  EXPECT_FALSE(allZero(raw.back())) << "the daemon was spinning the motors when it died";

  const auto after = changes_by_esc();
  ASSERT_EQ(after.size(), 4U) << "four ESC nodes expected in the trace";
  for (const auto& [node, changes] : after) {
    const qrecover::testing::EscTraceLine& last = changes.back();
    EXPECT_EQ(last.output, 0) << "ESC " << node << " still commanded";
    EXPECT_EQ(last.reason, "timeout") << "ESC " << node << " stopped by something else";
    EXPECT_GT(last.time_ns, last_command_ns) << "ESC " << node << " stopped before the kill";
  }
}

}  // namespace
