// Fault scenarios on the bench path: qrecover-emu plays a script of
// tools/emulator/scenarios/faults/ on its ESCs over vcan, its ICM-42688-P over spidev (CUSE) and
// the CAN interface itself, while qrecoverd hovers the vehicle, and the daemon's journal lines
// show the reaction docs/FAULTS.md promises. The same scripts run in process with exact assertions
// (tests/sim/FaultScenariosTest); here they prove the path through the kernel: a silent CAN node,
// spidev ioctls failing with EIO, error frames taken in through CAN_RAW_ERR_FILTER, the interface
// going down (ENETDOWN) and up, a flood filling the interface's queue (ENOBUFS), and the real
// daemon's loop stalled by its test-only flag. Timing in the VM is poor, so what happens and its
// accounting are asserted, never its timing, with generous timeouts.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/CsvTable.hpp"
#include "tests/support/DaemonBinary.hpp"
#include "tests/support/ShippedFiles.hpp"
#include "tests/support/Subprocess.hpp"
#include "tests/support/VcanLink.hpp"

namespace {

using namespace std::chrono_literals;
using qrecover::testing::runProgram;
using qrecover::testing::Subprocess;
using qrecover::testing::VcanLink;

class FaultScenarioOnVcan : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!VcanLink::available()) {
      GTEST_SKIP() << "needs vcan: run in tools/vm-run";
    }
    link_ = std::make_unique<VcanLink>("vcfault0");
    dir_ = std::filesystem::temp_directory_path() / ("qrecover-fault-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    config_ = (dir_ / "qrecoverd.toml").string();
    socket_ = "/tmp/qrecover-fault-" + std::to_string(getpid()) + ".sock";
    std::ofstream(config_) << "[can]\ninterface = \"vcfault0\"\n"
                           << "[esc]\nstatus_timeout_ms = 500\n"
                           << "[command]\nsocket_path = \"" << socket_
                           << "\"\ngroup = \"root\"\nsetpoint_timeout_ms = 1000\n"
                           << qrecover::testing::shippedGuardTableToml()
                           << "[imu]\nspi_device = \"/dev/spidev-qft-" << getpid() << "\"\n"
                           << "gyro_calibration_s = 0.3\n";
  }
  void TearDown() override {
    setpoints_.reset();
    daemon_.reset();
    emulator_.reset();
    link_.reset();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  /// The emulator holds the vehicle still for 25 s (the VM is slow to start, calibrate and arm:
  /// the first test of a cold VM took 20 s to get its daemon running), then
  /// plays the scenario (for up to 120 s: the tests stop it); the daemon arms and streams a level
  /// hover meanwhile, with `daemon_args` added to its command line.
  void flyScenario(const std::string& name, const std::vector<std::string>& daemon_args = {},
                   const std::string& setpoint_duration_s = "60") {
    emulator_ = std::make_unique<Subprocess>(
        std::vector<std::string>{QRECOVER_EMU_PATH, "--config", config_, "--scenario",
                                 std::string(QRECOVER_SCENARIOS) + "/faults/" + name + ".toml",
                                 "--hold", "25", "--duration", "120"},
        (dir_ / "emu.log").string());
    ASSERT_TRUE(emulator_->waitForOutput("ready on", 30s)) << emulator_->output();
    std::vector<std::string> daemon_argv{qrecover::testing::daemonBinaryFor(daemon_args),
                                         "--config", config_};
    daemon_argv.insert(daemon_argv.end(), daemon_args.begin(), daemon_args.end());
    daemon_ = std::make_unique<Subprocess>(daemon_argv, (dir_ / "daemon.log").string());
    ASSERT_TRUE(daemon_->waitForOutput("running on", 30s)) << daemon_->output();
    qrecover::testing::RunResult arm;
    for (int attempt = 0; attempt < 40; ++attempt) {
      arm = runProgram({QRECOVERCTL_PATH, "--socket", socket_, "arm"}, 10s);
      if (arm.status == 0) {
        break;
      }
      std::this_thread::sleep_for(200ms);
    }
    ASSERT_EQ(arm.status, 0) << arm.output << daemon_->output() << emulator_->output();
    // The shipped airframe's hover: mass 0.536 kg x g over four 16.95 N motors.
    setpoints_ = std::make_unique<Subprocess>(
        std::vector<std::string>{QRECOVERCTL_PATH, "--socket", socket_, "setpoint", "--thrust",
                                 "0.0775", "--duration", setpoint_duration_s},
        (dir_ / "setpoints.log").string());
    ASSERT_FALSE(emulator_->output().find("fault 1 of") != std::string::npos)
        << "armed only after the fault: the hold was too short for this VM";
    // "injected", or "not played here" for the daemon's side of a script (loop_stall, ...).
    ASSERT_TRUE(emulator_->waitForOutput("fault 1 of ", 60s)) << emulator_->output();
  }

  /// The sum of N over the daemon's journal lines "<prefix> value N".
  std::uint64_t sumOfValues(const std::string& prefix) const {
    const std::string log = daemon_->output();
    const std::regex line(prefix + " value ([0-9]+)");
    std::uint64_t sum = 0;
    for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator();
         ++it) {
      sum += std::stoull((*it)[1]);
    }
    return sum;
  }

  /// Waits until the lines "<prefix> value N" add up to at least `total`.
  bool waitForSum(const std::string& prefix, std::uint64_t total, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (sumOfValues(prefix) >= total) {
        return true;
      }
      std::this_thread::sleep_for(100ms);
    }
    return sumOfValues(prefix) >= total;
  }

  /// Stops the emulator and returns its summary.
  std::string stopEmulator() {
    emulator_->signal(SIGTERM);
    EXPECT_TRUE(emulator_->wait(20s).has_value());
    return emulator_->output();
  }

  qrecover::testing::RunResult ctl(const std::string& command) {
    return runProgram({QRECOVERCTL_PATH, "--socket", socket_, command}, 10s);
  }

  std::unique_ptr<VcanLink> link_;
  std::filesystem::path dir_;
  std::string config_, socket_;
  std::unique_ptr<Subprocess> emulator_, daemon_, setpoints_;
};

TEST_F(FaultScenarioOnVcan, AnEscThatStopsAnsweringOnTheBusMakesTheDaemonFailSafe) {
  flyScenario("esc_silent");
  EXPECT_TRUE(daemon_->waitForOutput("esc_stale motor 2", 20s)) << daemon_->output();
  EXPECT_TRUE(daemon_->waitForOutput("state_changed ARMED -> FAILSAFE", 20s)) << daemon_->output();
}

TEST_F(FaultScenarioOnVcan, SpidevTransfersFailingWithEioReachTheDaemonAsTransferErrors) {
  flyScenario("imu_transfer_errors");
  // The emulator's own count of the EIOs it returned, and the daemon's journal line for them.
  // (That five failures neither reset the sensor nor fail the vehicle safe is asserted in process,
  // tests/sim/FaultScenariosTest: here a stall of the VM could cause either by itself.)
  EXPECT_TRUE(daemon_->waitForOutput("imu_fault (imu_transfer_error)", 20s)) << daemon_->output();
  emulator_->signal(SIGTERM);
  ASSERT_TRUE(emulator_->wait(20s).has_value());
  std::smatch errors;
  const std::string summary = emulator_->output();
  ASSERT_TRUE(std::regex_search(summary, errors,
                                std::regex("spidev [^ ]+: messages [0-9]+, "
                                           "transfers [0-9]+, errors ([0-9]+)")))
      << summary;
  // At most the five the model fails; one failed ioctl may consume several (the model counts its
  // transfers, CUSE its messages).
  EXPECT_GE(std::stoi(errors[1]), 1) << summary;
  EXPECT_LE(std::stoi(errors[1]), 5) << summary;
}

TEST_F(FaultScenarioOnVcan, ErrorFramesOnTheBusReachTheDaemonThroughItsErrorFilterAndAreReported) {
  flyScenario("can_error_frames");
  // The emulator wrote 20 bus-error frames (CAN_ERR_FLAG); the daemon reports every one, in one
  // line or, if its loop read them across a second's hold-off, in two.
  EXPECT_TRUE(waitForSum("can_error_frames \\(can_bus_errors\\)", 20, 30s)) << daemon_->output();
  const std::string summary = stopEmulator();
  EXPECT_NE(summary.find("error frames sent 20 (failed 0)"), std::string::npos) << summary;
  EXPECT_EQ(sumOfValues("can_error_frames \\([a-z_]+\\)"), 20U) << daemon_->output();
}

TEST_F(FaultScenarioOnVcan, AnInterfaceThatGoesDownFailsSafeAndTheDaemonRecoversWhenItIsBack) {
  flyScenario("can_link_down");
  EXPECT_TRUE(daemon_->waitForOutput("can_link_down (can_link_down) value 1", 30s))
      << daemon_->output();
  EXPECT_TRUE(daemon_->waitForOutput("esc_stale motor", 30s)) << daemon_->output();
  EXPECT_TRUE(daemon_->waitForOutput("state_changed ARMED -> FAILSAFE", 30s)) << daemon_->output();
  EXPECT_TRUE(daemon_->waitForOutput("can_link_up value 1", 30s)) << daemon_->output();
  // Back on the bus: the ESCs report again, and once the operator disarms the daemon arms again.
  const std::string log = daemon_->output();
  const std::size_t up = log.find("can_link_up value 1");
  ASSERT_NE(up, std::string::npos);
  bool fresh_after = false;
  for (int waited = 0; waited < 300 && !fresh_after; ++waited) {
    fresh_after = daemon_->output().find("esc_fresh motor", up) != std::string::npos;
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_TRUE(fresh_after) << daemon_->output();
  setpoints_.reset();
  // Retried: in a loaded VM a reply can take longer than qrecoverctl waits.
  qrecover::testing::RunResult disarm;
  for (int attempt = 0; attempt < 20 && disarm.status != 0; ++attempt) {
    disarm = ctl("disarm");
  }
  EXPECT_EQ(disarm.status, 0) << disarm.output;
  qrecover::testing::RunResult arm;
  for (int attempt = 0; attempt < 50 && arm.status != 0; ++attempt) {
    arm = ctl("arm");
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_EQ(arm.status, 0) << arm.output << daemon_->output();
  const std::string summary = stopEmulator();
  EXPECT_NE(summary.find("link changes 2"), std::string::npos) << summary;
}

TEST_F(FaultScenarioOnVcan, AFloodThatFillsTheInterfacesQueueMakesTheDaemonDropAndReportFrames) {
  // vcan has no bandwidth: a token bucket at 150 kbit/s (1170 frames/s, more than the VM's
  // traffic of a few hundred cycles a second) stands for the bus, so that the flood keeps the
  // queue full.
  ASSERT_EQ(std::system("tc qdisc add dev vcfault0 root tbf rate 150kbit burst 160 limit 160"), 0);
  flyScenario("can_flood_long");
  const bool reported = daemon_->waitForOutput("can_tx_dropped (can_queue_full) value", 30s);
  // Every drop the journal reports is in the daemon's counter; the counter may hold the last
  // second's, not yet reported.
  std::this_thread::sleep_for(2s);
  const qrecover::testing::RunResult status = ctl("status");
  const std::string summary = stopEmulator();
  const std::string all = status.output + daemon_->output() + summary;
  EXPECT_TRUE(reported) << all;
  std::smatch dropped;
  ASSERT_TRUE(std::regex_search(status.output, dropped, std::regex("can_tx_dropped=([0-9]+)")))
      << all;
  EXPECT_GT(sumOfValues("can_tx_dropped \\(can_queue_full\\)"), 0U) << all;
  EXPECT_LE(sumOfValues("can_tx_dropped \\(can_queue_full\\)"), std::stoull(dropped[1])) << all;
  std::smatch refused;
  ASSERT_TRUE(std::regex_search(summary, refused, std::regex("refused, queue full: ([0-9]+)")))
      << summary;
  EXPECT_GT(std::stoull(refused[1]), 0U) << "the flood never filled the queue: " << all;
}

TEST_F(FaultScenarioOnVcan, TheRealLoopStalledByItsFlagReportsItsMissedPeriods) {
  QRECOVER_REQUIRE_TEST_HOOKS();
  // The script is the in-process one; here the daemon's own flag stalls its loop 100 ms in cycle
  // 8000 (after the arming: the VM makes a few hundred cycles a second).
  const std::string record = (dir_ / "cycles.csv").string();
  flyScenario("loop_stall", {"--test-only-stall-at-cycle", "8000", "--test-only-stall-ms", "100",
                             "--record", record});
  EXPECT_NE(emulator_->output().find("fault 1 of 1 not played here"), std::string::npos)
      << emulator_->output();
  bool past = false;
  for (int waited = 0; waited < 1200 && !past; ++waited) {
    std::smatch cycle;
    const std::string line = ctl("status").output;
    past = std::regex_search(line, cycle, std::regex("cycle=([0-9]+)")) &&
           std::stoull(cycle[1]) > 8200U;
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(past) << daemon_->output();
  // That the ESCs ride out a short stall (no command timeout, the vehicle stays armed) is asserted
  // in process (tests/sim/FaultScenariosTest): here a loaded VM stalls the emulator itself for
  // seconds, which times its ESCs out whatever the daemon does.
  stopEmulator();
  setpoints_.reset();
  daemon_->signal(SIGTERM);
  ASSERT_TRUE(daemon_->wait(20s).has_value());
  const std::string log = daemon_->output();
  std::smatch stopped;
  ASSERT_TRUE(std::regex_search(log, stopped, std::regex("missed periods ([0-9]+)"))) << log;
  const std::uint64_t missed = std::stoull(stopped[1]);
  // Every overrun line's periods are in the counter (the last second's may be unreported).
  EXPECT_GT(sumOfValues("overrun"), 0U) << log;
  EXPECT_LE(sumOfValues("overrun"), missed) << log;
  // The record: across the stalled cycle (index 7999) the missed periods rose by the stall's 100
  // at least (the VM may sleep longer, or lose records, which only adds).
  const qrecover::testing::CsvTable csv = qrecover::testing::CsvTable::read(record);
  ASSERT_GT(csv.rows(), 0U);
  const std::size_t cycle_column = csv.column("cycle");
  const std::size_t missed_column = csv.column("missed_periods");
  std::uint64_t before = 0;
  std::uint64_t after = 0;
  bool have_before = false;
  bool have_after = false;
  for (std::size_t row = 0; row < csv.rows(); ++row) {
    const auto cycle = static_cast<std::uint64_t>(csv.integer(row, cycle_column));
    const auto row_missed = static_cast<std::uint64_t>(csv.integer(row, missed_column));
    if (cycle <= 7999U) {
      before = row_missed;
      have_before = true;
    } else if (cycle >= 8000U && !have_after) {
      after = row_missed;
      have_after = true;
    }
  }
  ASSERT_TRUE(have_before && have_after);
  EXPECT_GE(after - before, 100U);
}

TEST_F(FaultScenarioOnVcan, ASetpointStreamThatStopsMakesTheRealDaemonFailSafe) {
  // qrecoverctl streams for 5 s and stops: the daemon's timeout is 1 s in this config.
  flyScenario("setpoint_stop", {}, "5");
  EXPECT_TRUE(daemon_->waitForOutput("setpoint_timeout (setpoint_timeout)", 60s))
      << daemon_->output();
  EXPECT_TRUE(daemon_->waitForOutput("state_changed ARMED -> FAILSAFE (setpoint_timeout)", 30s))
      << daemon_->output();
  EXPECT_NE(ctl("status").output.find("state=failsafe"), std::string::npos) << daemon_->output();
}

}  // namespace
