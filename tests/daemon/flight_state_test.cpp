// The state file a daemon leaves for the one systemd restarts (daemon/shell/FlightStateFile.hpp):
// what counts as in flight, the file's checks, the one resume per service run; and the service
// thread's pure parts (daemon/shell/ServiceSupervisor.hpp): when the loop counts
// as healthy for the watchdog, when the daemon is ready, what STATUS= says.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "daemon/shell/FlightStateFile.hpp"
#include "daemon/shell/ServiceSupervisor.hpp"

namespace qrecover::daemon {
namespace {

CycleRecord flyingCycle() {
  CycleRecord cycle;
  cycle.state = VehicleState::kArmed;
  cycle.setpoint_from_stream = true;
  cycle.mode = control::FlightMode::kRecovery;
  cycle.imu_status = ImuStatus::kReady;
  cycle.attitude_wxyz = {0.9F, 0.3F, -0.3F, 0.1F};  // unit
  cycle.gyro_bias_rad_s = {0.01F, -0.02F, 0.003F};
  return cycle;
}

constexpr double kHoverN = 0.536 * 9.80665;

// Armed, a setpoint stream running, the controller at `collective` of the hover thrust, and the
// vehicle's rates and world acceleration as given.
CycleRecord armedCycle(double collective, float rate_rad_s, float accel_m_s2) {
  CycleRecord cycle;
  cycle.state = VehicleState::kArmed;
  cycle.setpoint_from_stream = true;
  cycle.collective_setpoint_n = static_cast<float>(collective * kHoverN);
  cycle.rate_rad_s = {rate_rad_s, 0.0F, 0.0F};
  cycle.accel_world_m_s2 = {0.0F, 0.0F, -accel_m_s2};
  return cycle;
}

TEST(FlightEvidence, ABenchStreamAtRestOnTheGroundIsNotInFlight) {
  FlightEvidence evidence(kHoverN);
  // Props on, the stream at 0.9 of the hover thrust, the frame held by the ground: gyro noise and
  // the rotors' vibration only, for a minute at 20 Hz.
  for (int i = 0; i < 1200; ++i) {
    const float sign = (i % 2 == 0) ? 1.0F : -1.0F;
    EXPECT_FALSE(evidence.update(armedCycle(0.9, sign * 0.02F, sign * 1.5F))) << i;
  }
  // Moving it by hand with the stream at low thrust is no flight either.
  EXPECT_FALSE(evidence.update(armedCycle(0.2, 1.0F, 5.0F)));
}

TEST(FlightEvidence, ATakeOffThenAStillHoverAtHoverThrustIsInFlight) {
  FlightEvidence evidence(kHoverN);
  EXPECT_FALSE(evidence.update(armedCycle(0.3, 0.0F, 0.0F))) << "spinning up on the ground";
  EXPECT_TRUE(evidence.update(armedCycle(1.3, 0.05F, 2.9F))) << "the climb";
  for (int i = 0; i < 1200; ++i) {
    EXPECT_TRUE(evidence.update(armedCycle(1.0, 0.0F, 0.0F))) << "a still hover, " << i;
  }
  // FAILSAFE's descent (or its open loop, with no collective recorded) keeps it in flight.
  CycleRecord failsafe = armedCycle(0.0, 0.0F, 0.0F);
  failsafe.state = VehicleState::kFailsafe;
  EXPECT_TRUE(evidence.update(failsafe));
  failsafe.collective_setpoint_n = static_cast<float>(0.9 * kHoverN);
  EXPECT_TRUE(evidence.update(failsafe));
  // Landed: the thrust cut while ARMED in NORMAL ends it, and so does a disarm.
  EXPECT_FALSE(evidence.update(armedCycle(0.2, 0.0F, 0.0F)));
  EXPECT_TRUE(evidence.update(armedCycle(1.0, 0.5F, 0.0F))) << "a turn at hover thrust";
  CycleRecord disarmed = armedCycle(1.0, 0.5F, 3.0F);
  disarmed.state = VehicleState::kDisarmed;
  EXPECT_FALSE(evidence.update(disarmed));
  disarmed.state = VehicleState::kKilled;
  EXPECT_FALSE(evidence.update(disarmed));
}

TEST(FlightEvidence, ACollisionOrARecoveryInProgressIsInFlight) {
  for (const control::FlightMode mode :
       {control::FlightMode::kCollision, control::FlightMode::kIdling,
        control::FlightMode::kRecovery}) {
    FlightEvidence evidence(kHoverN);
    CycleRecord cycle = armedCycle(0.0, 0.0F, 0.0F);  // IDLING's motors, no collective
    cycle.setpoint_from_stream = false;
    cycle.mode = mode;
    EXPECT_TRUE(evidence.update(cycle)) << control::toString(mode);
    // Back in NORMAL at hover thrust (a resumed daemon, levelled): still in flight.
    EXPECT_TRUE(evidence.update(armedCycle(1.0, 0.0F, 0.0F))) << control::toString(mode);
  }
}

TEST(FlightState, RoundTripsThroughTheFile) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("qrecover-flight-state-" + std::to_string(getpid()));
  const FlightState written = flightStateOf(flyingCycle(), 123'456'789'000);
  std::string error;
  ASSERT_TRUE(writeFlightState(path.string(), written, error)) << error;
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".new"));
  const auto read = readFlightState(path.string()).state;
  std::filesystem::remove(path);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->written_ns, 123'456'789'000);
  EXPECT_EQ(read->state, VehicleState::kArmed);
  EXPECT_EQ(read->mode, control::FlightMode::kRecovery);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(read->attitude_wxyz[i], written.attitude_wxyz[i], 1e-7) << i;
  }
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(read->gyro_bias_rad_s[i], written.gyro_bias_rad_s[i], 1e-9) << i;
  }
  const FlightStateRead none = readFlightState(path.string());
  EXPECT_FALSE(none.state) << "no file, no state";
  EXPECT_EQ(none.ignored_because, "") << "and nothing to say";
}

TEST(FlightState, ATornOrForeignFileDoesNotParse) {
  const std::string text = formatFlightState(flightStateOf(flyingCycle(), 1));
  ASSERT_TRUE(parseFlightState(text));
  for (std::size_t cut = 0; cut + 2 < text.size(); cut += 7) {
    EXPECT_FALSE(parseFlightState(text.substr(0, cut))) << cut;
  }
  std::string other = text;
  other.replace(other.find("ARMED"), 5, "FLYING");
  EXPECT_FALSE(parseFlightState(other));
  EXPECT_FALSE(parseFlightState("qrecover-flight-state 1\n" + text.substr(text.find('\n') + 1)));
}

TEST(FlightState, ResumesOnlyWithinOneSecondAndArmed) {
  constexpr std::int64_t kWritten = 50'000'000'000;
  FlightState state = flightStateOf(flyingCycle(), kWritten);
  EXPECT_TRUE(resumesInFlight(state, kWritten));
  EXPECT_TRUE(resumesInFlight(state, kWritten + kFlightStateMaxAgeNs));
  EXPECT_FALSE(resumesInFlight(state, kWritten + kFlightStateMaxAgeNs + 1));
  EXPECT_FALSE(resumesInFlight(state, kWritten - 1)) << "from the future: another boot's";
  EXPECT_FALSE(resumesInFlight(std::nullopt, kWritten));
  EXPECT_TRUE(resumesInFlight(state, kWritten + 5'000'000'000, 5'000'000'000)) << "test-only";
  state.state = VehicleState::kFailsafe;
  EXPECT_TRUE(resumesInFlight(state, kWritten + 1));
  state.state = VehicleState::kDisarmed;
  EXPECT_FALSE(resumesInFlight(state, kWritten + 1));
  state.state = VehicleState::kKilled;
  EXPECT_FALSE(resumesInFlight(state, kWritten + 1));
}

// A directory of the test's own under /tmp, removed at the end.
class FlightStateDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("qrecover-flight-state-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void writeText(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
  }
  std::string readText(const std::string& name) const {
    std::ifstream in(path(name));
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  std::string validText() const { return formatFlightState(flightStateOf(flyingCycle(), 7)); }

  std::filesystem::path dir_;
};

TEST(FlightState, ImplausibleValuesAreRefusedWithTheReason) {
  const auto refusal = [](FlightState state) {
    std::string why;
    const bool taken = parseFlightState(formatFlightState(state), &why).has_value();
    return taken ? std::string("taken") : why;
  };
  const FlightState good = flightStateOf(flyingCycle(), 7);
  FlightState bad = good;
  bad.attitude_wxyz = {0.0, 0.0, 0.0, 0.0};
  EXPECT_EQ(refusal(bad), "its attitude is not a unit quaternion");
  bad.attitude_wxyz = {1.0, 0.0, std::nan(""), 0.0};
  EXPECT_EQ(refusal(bad), "its attitude is not finite");
  bad = good;
  bad.gyro_bias_rad_s = {1e300, 0.0, 0.0};
  EXPECT_EQ(refusal(bad), "its gyro bias is not finite or beyond 0.35 rad/s");
  bad.gyro_bias_rad_s = {0.0, -0.4, 0.0};
  EXPECT_EQ(refusal(bad), "its gyro bias is not finite or beyond 0.35 rad/s");
  bad = good;
  bad.written_ns = 0;
  EXPECT_EQ(refusal(bad), "its time is not a CLOCK_MONOTONIC time");
  EXPECT_EQ(refusal(good), "taken");
}

TEST(FlightState, AnEditedFileFailsItsChecksum) {
  const std::string text = formatFlightState(flightStateOf(flyingCycle(), 7));
  ASSERT_TRUE(parseFlightState(text));
  std::string edited = text;
  edited.replace(edited.find("ARMED"), 5, "KILLED");
  std::string why;
  EXPECT_FALSE(parseFlightState(edited, &why));
  EXPECT_EQ(why, "its checksum is wrong");
  edited = text;
  edited.replace(edited.find("written_ns 7"), 12, "written_ns 8");
  EXPECT_FALSE(parseFlightState(edited, &why));
  EXPECT_FALSE(parseFlightState(text + "extra\n")) << "nothing after end";
}

TEST_F(FlightStateDir, ASymbolicLinkIsNotFollowed) {
  writeText("elsewhere", validText());
  std::filesystem::create_symlink(path("elsewhere"), path("flight-state"));
  const FlightStateRead read = readFlightState(path("flight-state"));
  EXPECT_FALSE(read.state);
  EXPECT_EQ(read.ignored_because, "it is a symbolic link");
}

TEST_F(FlightStateDir, AFifoDoesNotBlockTheRead) {
  ASSERT_EQ(mkfifo(path("flight-state").c_str(), 0600), 0);
  std::atomic<bool> done{false};
  FlightStateRead read;
  std::thread reader([&] {
    read = readFlightState(path("flight-state"));
    done = true;
  });
  for (int i = 0; i < 200 && !done; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const bool returned_by_itself = done;
  if (!done) {  // blocked in open(): a writer unblocks it, so that the test ends
    const int fd = ::open(path("flight-state").c_str(), O_WRONLY | O_NONBLOCK);
    ::close(fd);
  }
  reader.join();
  EXPECT_TRUE(returned_by_itself) << "the read blocked on a FIFO";
  EXPECT_FALSE(read.state);
  EXPECT_EQ(read.ignored_because, "it is not a regular file");
}

TEST_F(FlightStateDir, AFileOfAnotherUserOrTooLargeIsNotTaken) {
  writeText("flight-state", validText());
  ASSERT_TRUE(readFlightState(path("flight-state")).state);
  ASSERT_EQ(::chown(path("flight-state").c_str(), ::geteuid() + 1000, ::getegid()), 0)
      << "the test runs as root (tools/test does)";
  const FlightStateRead foreign = readFlightState(path("flight-state"));
  EXPECT_FALSE(foreign.state);
  EXPECT_EQ(foreign.ignored_because, "it is owned by uid " + std::to_string(::geteuid() + 1000) +
                                         ", not by the daemon's " + std::to_string(::geteuid()));
  writeText("large", validText() + std::string(2000, '#'));
  const FlightStateRead large = readFlightState(path("large"));
  EXPECT_FALSE(large.state);
  EXPECT_EQ(large.ignored_because,
            "it is too large (" + std::to_string(validText().size() + 2000) + " bytes)");
}

TEST_F(FlightStateDir, TheWriterNeverWritesThroughASymbolicLink) {
  writeText("victim", "precious\n");
  std::filesystem::create_symlink(path("victim"), path("flight-state.new"));
  std::string error;
  ASSERT_TRUE(writeFlightState(path("flight-state"), flightStateOf(flyingCycle(), 7), error))
      << error;
  EXPECT_EQ(readText("victim"), "precious\n");
  EXPECT_TRUE(readFlightState(path("flight-state")).state);
  EXPECT_FALSE(std::filesystem::is_symlink(path("flight-state")));
  EXPECT_EQ(
      std::filesystem::status(path("flight-state")).permissions() & std::filesystem::perms::all,
      std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
}

// A crash loop in flight: the first restart resumes, every later one in the same service run
// starts DISARMED and says why.
TEST_F(FlightStateDir, ACrashLoopResumesOnlyOnce) {
  constexpr std::int64_t kNow = 50'000'000'000;
  std::string error;
  FlightState armed = flightStateOf(flyingCycle(), kNow - 100'000'000);
  ASSERT_TRUE(writeFlightState(path("flight-state"), armed, error));
  const ResumeDecision first =
      takePredecessorFlightState(path("flight-state"), path("resumed"), kNow, kFlightStateMaxAgeNs);
  ASSERT_TRUE(first.state) << first.message;
  EXPECT_EQ(first.command, CommandKind::kResumeInFlight);
  EXPECT_NE(first.message.find("resuming armed in RECOVERY"), std::string::npos) << first.message;
  EXPECT_FALSE(std::filesystem::exists(path("flight-state"))) << "used once";
  EXPECT_TRUE(std::filesystem::exists(path("resumed")));

  // The resumed daemon flew on and crashed again.
  ASSERT_TRUE(writeFlightState(path("flight-state"), armed, error));
  const ResumeDecision second =
      takePredecessorFlightState(path("flight-state"), path("resumed"), kNow, kFlightStateMaxAgeNs);
  EXPECT_FALSE(second.state);
  EXPECT_NE(second.message.find("resumed once already"), std::string::npos) << second.message;
  EXPECT_NE(second.message.find("starting DISARMED"), std::string::npos) << second.message;
  EXPECT_FALSE(std::filesystem::exists(path("flight-state")));
}

TEST_F(FlightStateDir, AFailsafePredecessorResumesInFailsafe) {
  constexpr std::int64_t kNow = 50'000'000'000;
  FlightState failsafe = flightStateOf(flyingCycle(), kNow - 100'000'000);
  failsafe.state = VehicleState::kFailsafe;
  failsafe.mode = control::FlightMode::kNormal;
  std::string error;
  ASSERT_TRUE(writeFlightState(path("flight-state"), failsafe, error));
  const ResumeDecision decision =
      takePredecessorFlightState(path("flight-state"), path("resumed"), kNow, kFlightStateMaxAgeNs);
  ASSERT_TRUE(decision.state);
  EXPECT_EQ(decision.command, CommandKind::kResumeInFailsafe);
  EXPECT_NE(decision.message.find("resuming in FAILSAFE"), std::string::npos) << decision.message;
}

TEST_F(FlightStateDir, AFileNotTakenIsRemovedAndSaysWhy) {
  writeText("flight-state", "qrecover-flight-state 2\nwritten_ns 1\n");
  const ResumeDecision decision = takePredecessorFlightState(path("flight-state"), path("resumed"),
                                                             50'000'000'000, kFlightStateMaxAgeNs);
  EXPECT_FALSE(decision.state);
  EXPECT_EQ(decision.message, "ignoring the state file " + path("flight-state") +
                                  ": it is incomplete or not of this format");
  EXPECT_FALSE(std::filesystem::exists(path("flight-state")));
  EXPECT_FALSE(std::filesystem::exists(path("resumed"))) << "no resume claimed";
  EXPECT_EQ(takePredecessorFlightState(path("flight-state"), path("resumed"), 1, 1).message, "")
      << "no file: nothing to say";
}

TEST(LoopHealth, HealthyOnlyWhileCyclesAdvanceWithBoundedMisses) {
  LoopHealthCheck check;
  EXPECT_FALSE(check.update({.cycles = 0})) << "not started";
  EXPECT_TRUE(check.update({.cycles = 250, .missed_periods = 0}));
  EXPECT_FALSE(check.update({.cycles = 250, .missed_periods = 0})) << "stalled";
  // The test VM: a third of the cycles run, two periods missed per cycle.
  EXPECT_TRUE(check.update({.cycles = 330, .missed_periods = 160}));
  static_assert(LoopHealthCheck::kMaxMissedPerCycle == 99, "at 1 kHz: at least 10 cycles a second");
  const std::uint64_t limit = LoopHealthCheck::kMaxMissedPerCycle;
  EXPECT_TRUE(check.update({.cycles = 331, .missed_periods = 160 + limit}));
  EXPECT_FALSE(check.update({.cycles = 332, .missed_periods = 160 + 2 * limit + 1}));
  EXPECT_TRUE(check.update({.cycles = 600, .missed_periods = 160 + 2 * limit + 1}));
}

TEST(ServiceStatus, ReadyOnlyWithTheImuReadyAndEveryEscReporting) {
  CycleRecord cycle;
  cycle.imu_status = ImuStatus::kCalibrating;
  cycle.esc_stale_mask = 0b1001;
  EXPECT_EQ(waitingFor(cycle), "the IMU (calibrating) and ESC 1,4");
  cycle.imu_status = ImuStatus::kReady;
  EXPECT_EQ(waitingFor(cycle), "ESC 1,4");
  cycle.esc_stale_mask = 0;
  EXPECT_EQ(waitingFor(cycle), "");
}

TEST(ServiceStatus, TheStatusLineSaysStateModeImuEscsAndLoop) {
  CycleRecord cycle = flyingCycle();
  cycle.esc_stale_mask = 0b0010;
  EXPECT_EQ(statusLine(cycle, {.cycles = 12345, .late_wakeups = 3, .missed_periods = 7}, 998.4),
            "ARMED, mode RECOVERY, IMU ready, ESC 2 not reporting; loop 998 Hz, 12345 cycles, "
            "3 late, 7 missed");
}

}  // namespace
}  // namespace qrecover::daemon
