// qrecoverd.service under a real systemd, in the test VM (tools/vm-run --systemd, label
// `systemd`): the units installed by `cmake --install` with the prefix /usr, the user from
// sysusers.d, the vehicle emulated by qrecover-emu (its ICM-42688-P through CUSE, its ESCs on a
// vcan can0), and the bus captured by the test. Each test asserts behaviour and accounting; the
// VM's timing is poor (software emulation: the loop runs at 300-400 Hz), so waits are generous
// and bounded by deadlines, and nothing is judged by its latency except the ESCs' own 250 ms
// command timeout, which the emulator applies.
//
// The IMU and the ESCs come from two emulators: one serves the IMU (its own ESCs on a bus nobody
// listens to), the other only the ESCs on can0, so that the test can hold the ESCs back and watch
// the unit wait for them before it is ready.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "can/dronecan/ArmingStatus.hpp"
#include "can/dronecan/RawCommand.hpp"
#include "tests/support/BusCapture.hpp"
#include "tests/support/DaemonBinary.hpp"
#include "tests/support/EscTrace.hpp"
#include "tests/support/Subprocess.hpp"
#include "tests/support/VcanLink.hpp"

namespace {

using namespace std::chrono_literals;
using qrecover::can::CanFrame;
using qrecover::testing::BusCapture;
using qrecover::testing::dataTypeOf;
using qrecover::testing::runProgram;
using qrecover::testing::RunResult;
using qrecover::testing::sourceNodeOf;
using qrecover::testing::Subprocess;
using qrecover::testing::VcanLink;

constexpr std::uint8_t kDaemonNode = 10;  // can.node_id of the shipped config
constexpr std::uint16_t kRawCommand = qrecover::dronecan::RawCommand::kDataTypeId;
constexpr std::uint16_t kArmingStatus = qrecover::dronecan::ArmingStatus::kDataTypeId;
constexpr const char* kUnit = "qrecoverd.service";
constexpr const char* kSpidev = "/dev/spidev-qrsd0";
constexpr const char* kSocket = "/run/qrecoverd/control.sock";
constexpr const char* kFlightState = "/run/qrecoverd/flight-state";
constexpr const char* kDropIn = "/etc/systemd/system/qrecoverd.service.d/50-test.conf";
// Test-only arguments for the next start only: the drop-in reads them from this file at every
// start, so that no daemon-reload happens while a daemon runs (one that did kept a stalled
// daemon's watchdog from firing in an earlier version of this test).
constexpr const char* kTestArgs = "/run/qrecover-test-args.env";
#ifndef QRECOVERD_TEST_HOOKS_PATH
#define QRECOVERD_TEST_HOOKS_PATH "" /* QRECOVER_REQUIRE_TEST_HOOKS() in SetUp skips every test */
#endif
// Where the test puts qrecoverd-test-hooks in the VM's throw-away overlay.
constexpr const char* kTestHooksDaemon = "/usr/local/libexec/qrecoverd-test-hooks";

RunResult sh(const std::string& command, std::chrono::milliseconds timeout = 60s) {
  return runProgram({"/bin/sh", "-c", command}, timeout);
}

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) {
    text.pop_back();
  }
  return text;
}

std::string property(const std::string& name) {
  return trimmed(sh(std::string("systemctl show --value -p ") + name + " " + kUnit).output);
}

bool waitFor(const std::function<bool()>& condition, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) {
      return true;
    }
    std::this_thread::sleep_for(100ms);
  }
  return condition();
}

bool waitActive(std::chrono::seconds timeout = 90s) {
  return waitFor([] { return property("ActiveState") == "active"; }, timeout);
}

std::string journalOf(const std::string& pid) {
  return sh("journalctl --no-pager -o cat _PID=" + pid).output;
}

std::vector<CanFrame> fromDaemon(const std::vector<CanFrame>& frames, std::uint16_t type,
                                 std::int64_t after_ns = 0) {
  std::vector<CanFrame> out;
  for (const CanFrame& f : frames) {
    if (sourceNodeOf(f) == kDaemonNode && dataTypeOf(f) == type && f.timestamp_ns > after_ns) {
      out.push_back(f);
    }
  }
  return out;
}
bool allZero(const CanFrame& raw_command) {
  return std::all_of(raw_command.data.begin(), raw_command.data.begin() + raw_command.dlc - 1,
                     [](std::uint8_t b) { return b == 0; });
}
bool armedStatus(const CanFrame& arming_status) {
  return arming_status.data[0] == qrecover::dronecan::ArmingStatus::kStatusFullyArmed;
}

// The daemon died (or its loop did) after its RawCommand at `last_command_ns`, and the next
// daemon's first frame came at `next_ns`: each of the four ESCs, spinning until then, went to
// zero on its own 250 ms timeout, and none turned again before the next daemon spoke.
void expectEscsStoppedOnTheirTimeout(const std::string& trace_path, std::int64_t last_command_ns,
                                     std::int64_t next_ns) {
  std::map<int, std::vector<qrecover::testing::EscTraceLine>>
      after;           // node -> changes after the last command
  std::string around;  // the trace near the gap, for a failure's message
  for (const qrecover::testing::EscTraceLine& line : qrecover::testing::readEscTrace(trace_path)) {
    if (line.time_ns > last_command_ns && line.time_ns < next_ns) {
      after[line.node].push_back(line);
    }
    if (line.time_ns > last_command_ns - 1'000'000'000 && line.time_ns < next_ns + 1'000'000'000) {
      around += std::to_string(line.time_ns - last_command_ns) + " ns: ESC " +
                std::to_string(line.node) + " -> " + std::to_string(line.output) + " (" +
                line.reason + ")\n";
    }
  }
  ASSERT_EQ(after.size(), 4U) << "every ESC stops once the commands stop; the next daemon spoke "
                              << next_ns - last_command_ns << " ns after the last command\n"
                              << around;
  for (const auto& [node, changes] : after) {
    ASSERT_EQ(changes.size(), 1U) << "ESC " << node << ": one change, to zero";
    EXPECT_EQ(changes[0].output, 0) << "ESC " << node;
    EXPECT_EQ(changes[0].reason, "timeout") << "ESC " << node;
    // The ESC's own 250 ms timeout stopped it, never earlier: a slow VM only makes it later,
    // so there is no upper bound here (the timeout's exact value is tested in process,
    // EmulatedEsc.NoCommandFor250MsForcesZeroAndNeedsAZeroCommandAgain, on a manual clock).
    EXPECT_GE(changes[0].time_ns - last_command_ns, 200'000'000) << "ESC " << node;
  }
}

class ServiceUnderSystemd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!underSystemdInVm() || std::string(QRECOVERD_TEST_HOOKS_PATH).empty()) {
      return;
    }
    // Once per boot: the package's files in place, the user, the vehicle's bus, the test's
    // config and the drop-in that lets the daemon open the emulator's CUSE device.
    if (std::filesystem::exists("/run/qrecover-service-test-installed")) {
      return;
    }
    const RunResult install = sh("cmake --install " QRECOVER_BUILD_DIR " --prefix /usr");
    ASSERT_EQ(install.status, 0) << install.output;
    // The unit runs qrecoverd-test-hooks, so that a test can stall its loop or widen its resume
    // window (QRECOVER_TEST_ARGS); /usr/bin/qrecoverd has no such options.
    const RunResult hooks =
        sh("install -D -m 755 " QRECOVERD_TEST_HOOKS_PATH " " + std::string(kTestHooksDaemon));
    ASSERT_EQ(hooks.status, 0) << hooks.output;
    ASSERT_EQ(sh("systemd-sysusers").status, 0);
    // What the package's udev rule (systemd/udev/60-qrecover-cpu-dma-latency.rules) does at boot
    // on a vehicle; the VM runs the host's userland, which has no udev.
    const RunResult latency =
        sh("chgrp qrecover /dev/cpu_dma_latency && chmod 0660 /dev/cpu_dma_latency");
    ASSERT_EQ(latency.status, 0) << latency.output;
    {
      std::ofstream config("/etc/qrecover/qrecoverd.toml");
      config << "# The test VM: generous timeouts (its timing is poor).\n"
             << "[esc]\nstatus_timeout_ms = 1000\n"
             << "[imu]\nspi_device = \"" << kSpidev << "\"\ngyro_calibration_s = 0.3\n"
             << "[command]\nsetpoint_timeout_ms = 1000\n";
    }
    std::filesystem::create_directories("/etc/systemd/system/qrecoverd.service.d");
    // The emulator's device is a CUSE one (its own major), not the vehicle's spidev.
    std::ofstream(kDropIn) << "[Service]\nDeviceAllow=" << kSpidev << " rw\n"
                           << "EnvironmentFile=-" << kTestArgs << "\nExecStart=\n"
                           << "ExecStart=" << kTestHooksDaemon
                           << " --config /etc/qrecover/qrecoverd.toml"
                           << " $QRECOVER_TEST_ARGS\n";
    ASSERT_EQ(sh("systemctl daemon-reload").status, 0);
    std::ofstream("/run/qrecover-service-test-installed") << "1\n";
  }

  static bool underSystemdInVm() {
    std::ifstream comm("/proc/1/comm");
    std::string init;
    comm >> init;
    const char* in_vm = std::getenv("QRECOVER_IN_VM");
    return init == "systemd" && in_vm != nullptr && std::string(in_vm) == "1" &&
           VcanLink::available() && std::filesystem::exists("/dev/cuse");
  }

  void SetUp() override {
    QRECOVER_REQUIRE_TEST_HOOKS();
    if (!underSystemdInVm()) {
      GTEST_SKIP() << "needs systemd as PID 1, vcan and CUSE: run in tools/vm-run --systemd";
    }
    ASSERT_TRUE(std::filesystem::exists("/run/qrecover-service-test-installed"));
    sh(std::string("systemctl stop ") + kUnit + "; systemctl reset-failed " + kUnit);
    link_ = std::make_unique<VcanLink>("can0");
    imu_link_ = std::make_unique<VcanLink>("vcsdimu0");
    dir_ = std::filesystem::temp_directory_path() /
           ("qrecover-service-test-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    trace_ = (dir_ / "esc-trace.csv").string();
  }

  void TearDown() override {
    sh(std::string("systemctl stop ") + kUnit + "; systemctl reset-failed " + kUnit);
    std::filesystem::remove(kTestArgs);
    escs_.reset();
    imu_.reset();
    imu_link_.reset();
    link_.reset();
  }

  // The IMU, served as /dev/spidev-qrsd0 (its ESCs on a bus of their own), given to the
  // daemon's user as the shipped udev rule does on a bench.
  void startImu() {
    imu_ = std::make_unique<Subprocess>(
        std::vector<std::string>{QRECOVER_EMU_PATH, "--config", "/etc/qrecover/qrecoverd.toml",
                                 "--interface", "vcsdimu0", "--duration", "900"},
        (dir_ / "emu-imu.log").string());
    ASSERT_TRUE(imu_->waitForOutput("ready on", 60s)) << imu_->output();
    ASSERT_EQ(sh(std::string("chown qrecoverd ") + kSpidev).status, 0);
  }

  // The IMU of a vehicle in flight: held still where it starts (50 m up) for `hold_s`, long
  // enough for the first daemon to measure its gyro bias, then released into a hover at the
  // hover command, turning about its vertical at 45 deg/s: airborne evidence (FlightEvidence)
  // for as long as the test runs, and no ground to fall onto. Its motors hold the hover command
  // whatever the daemon sends (its own ESCs are on a bus of their own).
  void startImuInFlight(int hold_s) {
    const std::string scenario = (dir_ / "hover-turning.toml").string();
    std::ofstream(scenario) << "[run]\nmode = \"free\"\nduration_s = 900.0\nhover_command = true\n"
                            << "[initial]\nposition_m = [0.0, 0.0, -50.0]\n"
                            << "rate_deg_s = [0.0, 0.0, 45.0]\n"
                            // Nothing to hit and one RK4 step per sample: the emulator's CUSE
                            // thread shares the daemon's CPU, and the VM emulates it in software.
                            << "[scene]\nground = false\n[physics]\nmax_substep_s = 0.001\n"
                            // The spin is the evidence of flight a resumed daemon must see again:
                            // the rotors' drag at the hubs would damp it within seconds.
                            << "drag_rotor_n_per_rad_s_m_s = 0.0\n"
                            // Without the rotors' vibration the held vehicle is at rest for the
                            // gyro bias window, as one on the ground with its motors off.
                            << "[imu]\nvibration_m_s2 = 0.0\n";
    imu_ = std::make_unique<Subprocess>(
        std::vector<std::string>{QRECOVER_EMU_PATH, "--config", "/etc/qrecover/qrecoverd.toml",
                                 "--interface", "vcsdimu0", "--scenario", scenario, "--open-loop",
                                 "--hold", std::to_string(hold_s), "--duration", "900"},
        (dir_ / "emu-imu.log").string());
    ASSERT_TRUE(imu_->waitForOutput("ready on", 60s)) << imu_->output();
    imu_started_ = std::chrono::steady_clock::now();
    ASSERT_EQ(sh(std::string("chown qrecoverd ") + kSpidev).status, 0);
  }

  // Waits until the daemon's state file shows it in flight with `state` (the service thread
  // writes it only on the vehicle's own evidence).
  static bool waitForFlightState(const std::string& state, std::chrono::seconds timeout) {
    return waitFor(
        [&] {
          std::ifstream file(kFlightState);
          std::stringstream text;
          text << file.rdbuf();
          return text.str().find("\nstate " + state + "\n") != std::string::npos;
        },
        timeout);
  }

  // The four ESCs on can0, every output change in the trace.
  void startEscs() {
    escs_ = std::make_unique<Subprocess>(
        std::vector<std::string>{QRECOVER_EMU_PATH, "--config", "/etc/qrecover/qrecoverd.toml",
                                 "--no-imu", "--duration", "900", "--trace", trace_},
        (dir_ / "emu-escs.log").string());
    ASSERT_TRUE(escs_->waitForOutput("ready on", 60s)) << escs_->output();
  }

  void startService() {
    ASSERT_EQ(sh(std::string("systemctl start ") + kUnit, 120s).status, 0)
        << sh(std::string("systemctl status --no-pager -l ") + kUnit).output
        << sh("journalctl --no-pager -o cat -u qrecoverd | tail -n 60").output;
    ASSERT_EQ(property("ActiveState"), "active");
  }

  RunResult ctl(const std::vector<std::string>& args) {
    std::vector<std::string> argv{"/usr/bin/qrecoverctl", "--socket", kSocket};
    argv.insert(argv.end(), args.begin(), args.end());
    return runProgram(argv, 20s);
  }

  void arm() {
    const RunResult armed = ctl({"arm"});
    ASSERT_EQ(armed.status, 0) << armed.output;
  }

  // Kills the main process with `signal_number` and waits for systemd to have started another
  // one and for it to be ready; its pid.
  std::string killAndAwaitRestart(const std::string& pid, const std::string& restarts) {
    EXPECT_EQ(::kill(std::stoi(pid), SIGKILL), 0);
    const bool restarted = waitFor(
        [&] {
          return property("NRestarts") != restarts && property("ActiveState") == "active" &&
                 property("MainPID") != pid && property("MainPID") != "0";
        },
        120s);
    EXPECT_TRUE(restarted) << sh(std::string("systemctl status --no-pager -l ") + kUnit).output;
    return property("MainPID");
  }

  // When systemd started the current main process, on CLOCK_MONOTONIC (the capture's clock).
  static std::int64_t mainStartNs() {
    return std::stoll(property("ExecMainStartTimestampMonotonic")) * 1000;
  }

  // The bus around a daemon's death: its last RawCommand (spinning the motors) before its
  // successor started at `next_start_ns`, the successor's zeros and DISARMED only, and the ESCs
  // stopping on their own timeout in between. The old daemon's last RawCommand's time.
  std::int64_t expectDeathAndADisarmedSuccessor(const BusCapture& capture,
                                                std::int64_t next_start_ns) {
    const auto raw = fromDaemon(capture.frames(), kRawCommand);
    const auto first_new = std::find_if(
        raw.begin(), raw.end(), [&](const CanFrame& f) { return f.timestamp_ns >= next_start_ns; });
    EXPECT_NE(first_new, raw.begin()) << "no frame of the old daemon";
    EXPECT_NE(first_new, raw.end()) << "no frame of the new daemon";
    if (first_new == raw.begin() || first_new == raw.end()) {
      return 0;
    }
    const CanFrame& last_old = *(first_new - 1);
    EXPECT_FALSE(allZero(last_old)) << "the old daemon was spinning the motors when it died";
    const auto commanded =
        std::count_if(first_new, raw.end(), [](const CanFrame& f) { return !allZero(f); });
    EXPECT_EQ(commanded, 0) << "the restarted daemon sent a non-zero command";
    const auto armed_status =
        fromDaemon(capture.frames(), kArmingStatus, first_new->timestamp_ns - 1);
    EXPECT_FALSE(armed_status.empty());
    EXPECT_EQ(std::count_if(armed_status.begin(), armed_status.end(), armedStatus), 0)
        << "the restarted daemon announced ARMED";
    expectEscsStoppedOnTheirTimeout(trace_, last_old.timestamp_ns, first_new->timestamp_ns);
    return last_old.timestamp_ns;
  }

  std::unique_ptr<VcanLink> link_, imu_link_;
  std::filesystem::path dir_;
  std::string trace_;
  std::unique_ptr<Subprocess> imu_, escs_;
  std::chrono::steady_clock::time_point imu_started_{};
};

TEST_F(ServiceUnderSystemd, TheInstalledUnitsVerifyCleanAndAreConfined) {
  const RunResult verify =
      sh("systemd-analyze verify --man=no /usr/lib/systemd/system/qrecoverd.service "
         "/usr/lib/systemd/system/qrecover-emu.service 2>&1");
  EXPECT_EQ(verify.status, 0) << verify.output;
  EXPECT_EQ(trimmed(verify.output), "") << verify.output;
  const RunResult security = sh("systemd-analyze security --threshold=20 qrecoverd.service 2>&1");
  EXPECT_EQ(security.status, 0) << security.output;
  const auto at = security.output.find("Overall exposure level for qrecoverd.service: ");
  ASSERT_NE(at, std::string::npos) << security.output;
  std::cout << security.output.substr(at) << "\n";
  EXPECT_LE(std::stod(security.output.substr(at + 46)), 2.0);
}

TEST_F(ServiceUnderSystemd, ActiveOnlyOnceTheImuAndEveryEscReportAndStopEndsWithZeros) {
  startImu();
  ASSERT_EQ(sh(std::string("systemctl start --no-block ") + kUnit).status, 0);
  // The IMU gets ready; without ESCs the daemon keeps waiting, and so does the unit.
  ASSERT_TRUE(waitFor([] { return property("StatusText").find("waiting for ESC") == 0; }, 90s))
      << property("StatusText") << "\n"
      << sh("journalctl --no-pager -o cat -u qrecoverd").output;
  EXPECT_EQ(property("ActiveState"), "activating");
  std::this_thread::sleep_for(3s);
  EXPECT_EQ(property("ActiveState"), "activating") << property("StatusText");
  EXPECT_EQ(property("NRestarts"), "0");

  startEscs();
  ASSERT_TRUE(waitActive()) << property("StatusText");
  // READY=1 meant what it says: the daemon arms at the first request.
  const std::string status = property("StatusText");
  EXPECT_NE(status.find("IMU ready, ESCs fresh"), std::string::npos) << status;
  arm();
  const RunResult shown = ctl({"status"});
  EXPECT_NE(shown.output.find("state=armed"), std::string::npos) << shown.output;
  // It runs as qrecoverd, not root, with one capability: CAP_NET_BIND_SERVICE (bit 10) for the
  // DDS discovery port below 1024 that no other user can take (docs/TELEMETRY.md).
  const std::string pid = property("MainPID");
  const RunResult owner = sh("ps -o user= -p " + pid);
  EXPECT_EQ(trimmed(owner.output), "qrecoverd");
  const RunResult caps = sh("grep CapEff /proc/" + pid + "/status");
  EXPECT_NE(caps.output.find("0000000000000400"), std::string::npos) << caps.output;
  // The loop runs SCHED_FIFO all the same (its thread at loop.priority 80).
  const RunResult policy = sh("ps -L -o cls=,rtprio= -p " + pid + " | grep -c '^ *FF *80'");
  EXPECT_EQ(trimmed(policy.output), "1") << sh("ps -L -o tid,cls,rtprio,comm -p " + pid).output;
  // Under the unit's device policy and system-call filter it holds the CPU wake-up latency
  // (udev gave the device to its group) and gave its socket the group without a chown.
  const std::string journal = journalOf(pid);
  EXPECT_EQ(journal.find("cpu_dma_latency"), std::string::npos) << journal;
  EXPECT_EQ(journal.find(std::string("command socket ") + kSocket + ":"), std::string::npos)
      << journal;
  EXPECT_EQ(trimmed(sh(std::string("stat -c '%G %a' ") + kSocket).output), "qrecover 660");

  // `systemctl stop` while armed: zero commands, then DISARMED, then silence.
  BusCapture capture("can0");
  std::this_thread::sleep_for(1s);
  ASSERT_EQ(sh(std::string("systemctl stop ") + kUnit, 60s).status, 0);
  EXPECT_EQ(property("ActiveState"), "inactive");
  EXPECT_EQ(property("Result"), "success");
  std::this_thread::sleep_for(500ms);
  capture.stop();
  EXPECT_EQ(capture.drops(), 0U);
  const auto raw = fromDaemon(capture.frames(), kRawCommand);
  const auto arming = fromDaemon(capture.frames(), kArmingStatus);
  ASSERT_GT(raw.size(), 10U);
  ASSERT_FALSE(arming.empty());
  EXPECT_FALSE(allZero(raw.front())) << "armed at idle until the stop";
  EXPECT_TRUE(allZero(raw.back())) << "the last RawCommand is all zeros";
  EXPECT_FALSE(armedStatus(arming.back())) << "the last ArmingStatus is DISARMED";
  EXPECT_GT(arming.back().timestamp_ns, raw.back().timestamp_ns) << "DISARMED after the zeros";
  // The ESCs stopped on the daemon's word, not on their timeout.
  for (const qrecover::testing::EscTraceLine& line : qrecover::testing::readEscTrace(trace_)) {
    if (line.time_ns > raw.front().timestamp_ns) {
      EXPECT_NE(line.reason, "timeout") << "ESC " << line.node;
    }
  }
}

TEST_F(ServiceUnderSystemd, AStalledLoopFiresTheWatchdogAndSystemdRestartsIt) {
  startImu();
  startEscs();
  // The loop stalls for 5 s (WatchdogSec=1s) at cycle 4000, after READY; the restarted daemon
  // runs without the flag.
  std::ofstream(kTestArgs)
      << "QRECOVER_TEST_ARGS=--test-only-stall-at-cycle 4000 --test-only-stall-ms 5000\n";
  startService();
  std::filesystem::remove(kTestArgs);
  arm();
  BusCapture capture("can0");
  const std::string pid = property("MainPID");
  const std::string restarts = property("NRestarts");
  ASSERT_TRUE(waitFor(
      [&] {
        return property("NRestarts") != restarts && property("ActiveState") == "active" &&
               property("MainPID") != pid;
      },
      180s))
      << sh(std::string("systemctl status --no-pager -l ") + kUnit).output;
  const std::int64_t next_start_ns = mainStartNs();
  const RunResult status = ctl({"status"});
  EXPECT_NE(status.output.find("state=disarmed"), std::string::npos) << status.output;
  std::this_thread::sleep_for(1s);
  capture.stop();

  const std::string manager = sh("journalctl --no-pager -o cat _PID=1 -u qrecoverd").output;
  EXPECT_NE(manager.find("Watchdog timeout"), std::string::npos) << manager;
  EXPECT_NE(journalOf(pid).find("the loop stalled"), std::string::npos) << journalOf(pid);
  const std::int64_t last_old_ns = expectDeathAndADisarmedSuccessor(capture, next_start_ns);
  // The old daemon fell silent for the watchdog's second, and more, before its successor.
  EXPECT_GT(next_start_ns - last_old_ns, 1'000'000'000);
}

// kill -9 of a daemon armed on the ground: the restarted daemon stays disarmed.
TEST_F(ServiceUnderSystemd, KillNineOnTheGroundRestartsItDisarmed) {
  startImu();
  startEscs();
  std::ofstream(kTestArgs) << "QRECOVER_TEST_ARGS=--test-only-resume-within-ms 10000\n";
  startService();
  arm();
  BusCapture capture("can0");
  std::this_thread::sleep_for(1s);
  EXPECT_FALSE(std::filesystem::exists(kFlightState)) << "armed at idle is not in flight";
  const std::string next = killAndAwaitRestart(property("MainPID"), property("NRestarts"));
  const std::int64_t next_start_ns = mainStartNs();
  const RunResult status = ctl({"status"});
  EXPECT_NE(status.output.find("state=disarmed"), std::string::npos) << status.output;
  std::this_thread::sleep_for(2s);
  capture.stop();
  EXPECT_EQ(capture.drops(), 0U);
  EXPECT_EQ(journalOf(next).find("resuming"), std::string::npos) << journalOf(next);
  expectDeathAndADisarmedSuccessor(capture, next_start_ns);
}

// kill -9 of a daemon armed in flight: it resumes armed in RECOVERY and flies the motors again;
// its setpoint timeout runs from the resume, so without a new stream it ends in FAILSAFE.
TEST_F(ServiceUnderSystemd, KillNineInFlightResumesInRecovery) {
  startImuInFlight(40);
  startEscs();
  // A restart takes seconds in the VM (software emulation) where a vehicle's computer takes a
  // fraction of one: the state file may be 10 s old here instead of 1 s.
  std::ofstream(kTestArgs) << "QRECOVER_TEST_ARGS=--test-only-resume-within-ms 10000\n";
  startService();
  arm();
  // In flight: a setpoint stream near the hover thrust, for longer than the test; the vehicle's
  // own motion (once the emulator releases it) is the evidence, not the stream.
  Subprocess stream({"/usr/bin/qrecoverctl", "--socket", kSocket, "setpoint", "--thrust", "0.08",
                     "--duration", "120"},
                    (dir_ / "stream.log").string());
  ASSERT_TRUE(waitForFlightState("ARMED", 90s)) << ctl({"status"}).output;
  BusCapture capture("can0");
  std::this_thread::sleep_for(500ms);
  const std::string next = killAndAwaitRestart(property("MainPID"), property("NRestarts"));
  const std::int64_t next_start_ns = mainStartNs();
  ASSERT_TRUE(
      waitFor([&] { return journalOf(next).find("setpoint_timeout") != std::string::npos; }, 30s))
      << journalOf(next);
  EXPECT_NE(ctl({"status"}).output.find("state=failsafe"), std::string::npos);

  const std::string journal = journalOf(next);
  ASSERT_NE(journal.find("resuming armed in RECOVERY"), std::string::npos) << journal;
  EXPECT_NE(journal.find("state_changed DISARMED -> ARMED (resumed_in_flight)"), std::string::npos)
      << journal;
  EXPECT_NE(journal.find("mode_changed NORMAL -> RECOVERY (resumed)"), std::string::npos)
      << journal;
  EXPECT_NE(journal.find("state_changed ARMED -> FAILSAFE (setpoint_timeout)"), std::string::npos)
      << journal;
  // The new daemon flies the motors again, after the zero command AM32 needs.
  ASSERT_EQ(sh(std::string("systemctl stop ") + kUnit, 60s).status, 0);
  capture.stop();
  const auto raw = fromDaemon(capture.frames(), kRawCommand);
  const auto first_new = std::find_if(
      raw.begin(), raw.end(), [&](const CanFrame& f) { return f.timestamp_ns >= next_start_ns; });
  ASSERT_NE(first_new, raw.begin()) << "no frame of the old daemon";
  ASSERT_NE(first_new, raw.end()) << "no frame of the new daemon";
  EXPECT_FALSE(allZero(*(first_new - 1))) << "the old daemon was flying when it died";
  EXPECT_TRUE(allZero(*first_new)) << "a zero command first";
  const auto flying =
      std::count_if(first_new, raw.end(), [](const CanFrame& f) { return !allZero(f); });
  EXPECT_GT(flying, 0) << "the resumed daemon never commanded the motors";
  expectEscsStoppedOnTheirTimeout(trace_, (first_new - 1)->timestamp_ns, first_new->timestamp_ns);
  // A clean stop removes the state file: the next start never resumes.
  EXPECT_FALSE(std::filesystem::exists(kFlightState));
}

// kill -9 of a daemon in FAILSAFE in flight (its stream stopped): the successor resumes in
// FAILSAFE, never ARMED. Killed again and again in flight, the service re-arms no more: the
// next daemons start DISARMED and say why.
TEST_F(ServiceUnderSystemd, KillNineInFailsafeResumesInFailsafeAndACrashLoopReArmsOnce) {
  startImuInFlight(40);
  startEscs();
  std::ofstream(kTestArgs) << "QRECOVER_TEST_ARGS=--test-only-resume-within-ms 10000\n";
  startService();
  arm();
  // Once the vehicle flies (the emulator releases it), the stream runs out: FAILSAFE.
  const auto released = imu_started_ + 42s;
  std::this_thread::sleep_until(released);
  const RunResult stream = runProgram({"/usr/bin/qrecoverctl", "--socket", kSocket, "setpoint",
                                       "--thrust", "0.08", "--duration", "3"},
                                      30s);
  ASSERT_EQ(stream.status, 0) << stream.output;
  ASSERT_TRUE(waitForFlightState("FAILSAFE", 60s)) << ctl({"status"}).output;

  BusCapture capture("can0");
  std::vector<std::string> pids{property("MainPID")};
  pids.push_back(killAndAwaitRestart(pids.back(), property("NRestarts")));
  const std::int64_t resumed_start_ns = mainStartNs();
  ASSERT_TRUE(waitFor(
      [&] { return ctl({"status"}).output.find("state=failsafe") != std::string::npos; }, 30s))
      << ctl({"status"}).output << journalOf(pids.back());
  const std::string resumed = journalOf(pids.back());
  EXPECT_NE(resumed.find("resuming in FAILSAFE"), std::string::npos) << resumed;
  EXPECT_NE(resumed.find("state_changed DISARMED -> FAILSAFE (resumed_in_flight)"),
            std::string::npos)
      << resumed;
  EXPECT_EQ(resumed.find("-> ARMED"), std::string::npos) << resumed;

  // The resumed daemon flies FAILSAFE's descent and writes its own state file; killed, its
  // successor does not resume, nor does the next.
  ASSERT_TRUE(waitForFlightState("FAILSAFE", 60s)) << ctl({"status"}).output;
  std::int64_t disarmed_start_ns = 0;
  for (int crash = 0; crash < 2; ++crash) {
    pids.push_back(killAndAwaitRestart(pids.back(), property("NRestarts")));
    disarmed_start_ns = crash == 0 ? mainStartNs() : disarmed_start_ns;
    const RunResult status = ctl({"status"});
    EXPECT_NE(status.output.find("state=disarmed"), std::string::npos) << status.output;
  }
  std::this_thread::sleep_for(2s);
  capture.stop();
  const std::string refused = journalOf(pids[2]);
  EXPECT_NE(refused.find("resumed once already"), std::string::npos) << refused;
  EXPECT_NE(refused.find("starting DISARMED"), std::string::npos) << refused;
  int resumes = 0;
  for (const std::string& pid : pids) {
    resumes += journalOf(pid).find("resumed_in_flight") != std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(resumes, 1) << "one resume in a crash loop";

  // On the bus: the resumed daemon commanded the motors; the daemons after it only zeros and
  // DISARMED.
  const auto raw = fromDaemon(capture.frames(), kRawCommand, resumed_start_ns);
  EXPECT_GT(std::count_if(raw.begin(), raw.end(), [](const CanFrame& f) { return !allZero(f); }),
            0);
  const auto after = fromDaemon(capture.frames(), kRawCommand, disarmed_start_ns);
  ASSERT_FALSE(after.empty());
  EXPECT_TRUE(std::all_of(after.begin(), after.end(), allZero));
  const auto arming = fromDaemon(capture.frames(), kArmingStatus, disarmed_start_ns);
  EXPECT_EQ(std::count_if(arming.begin(), arming.end(), armedStatus), 0);
}

}  // namespace
