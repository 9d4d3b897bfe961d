// Fault scenarios on the bench path: qrecover-emu plays a script of
// tools/emulator/scenarios/faults/ on its ESCs over vcan and its ICM-42688-P over spidev (CUSE)
// while qrecoverd hovers the vehicle, and the daemon's journal lines show the reaction
// docs/FAULTS.md promises. The same scripts run in process with exact assertions
// (tests/sim/FaultScenariosTest); here they prove the path through the kernel: a silent CAN node,
// and spidev ioctls failing with EIO. Timing in the VM is poor, so only the order of what happens
// is asserted, with generous timeouts.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <thread>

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

  /// The emulator holds the vehicle still for 15 s (the VM is slow to calibrate and arm), then
  /// plays the scenario; the daemon arms and streams a level hover meanwhile.
  void flyScenario(const std::string& name) {
    emulator_ = std::make_unique<Subprocess>(
        std::vector<std::string>{QRECOVER_EMU_PATH, "--config", config_, "--scenario",
                                 std::string(QRECOVER_SCENARIOS) + "/faults/" + name + ".toml",
                                 "--hold", "15"},
        (dir_ / "emu.log").string());
    ASSERT_TRUE(emulator_->waitForOutput("ready on", 30s)) << emulator_->output();
    daemon_ =
        std::make_unique<Subprocess>(std::vector<std::string>{QRECOVERD_PATH, "--config", config_},
                                     (dir_ / "daemon.log").string());
    ASSERT_TRUE(daemon_->waitForOutput("running on", 30s)) << daemon_->output();
    qrecover::testing::RunResult arm;
    for (int attempt = 0; attempt < 40; ++attempt) {
      arm = runProgram({QRECOVERCTL_PATH, "--socket", socket_, "arm"}, 10s);
      if (arm.status == 0) {
        break;
      }
      std::this_thread::sleep_for(200ms);
    }
    ASSERT_EQ(arm.status, 0) << arm.output << daemon_->output();
    // The shipped airframe's hover: mass 0.536 kg x g over four 16.95 N motors.
    setpoints_ = std::make_unique<Subprocess>(
        std::vector<std::string>{QRECOVERCTL_PATH, "--socket", socket_, "setpoint", "--thrust",
                                 "0.0775", "--duration", "60"},
        (dir_ / "setpoints.log").string());
    ASSERT_FALSE(emulator_->output().find("fault 1 of") != std::string::npos)
        << "armed only after the fault: the hold was too short for this VM";
    ASSERT_TRUE(emulator_->waitForOutput("fault 1 of 1 injected", 60s)) << emulator_->output();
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

}  // namespace
