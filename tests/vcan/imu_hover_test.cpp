// The IMU path end to end, as it runs on the vehicle: qrecover-emu holds the vehicle in a
// prescribed hover (rolled 3 deg, tools/emulator/scenarios/hover.toml) and serves its
// ICM-42688-P as a spidev device through CUSE; qrecoverd reads it with its one spidev backend,
// its driver, the mounting calibration, the gyro bias at rest and the attitude estimator.
//
//  - samples arrive at the ODR (1 kHz here, the sensor's clock +100 ppm against the host's):
//    every sample the window should hold is received, or lost to a counted FIFO overflow;
//  - the estimated tilt agrees with the emulator's ground truth within 1 deg RMS. The modelled
//    accelerometer errors are ImuParams' defaults: bias (+20, -20, +20) mg and scale errors
//    (+0.3, -0.2, +0.4) %; the test's config carries the matching calibration
//    (imu.accel_offset_m_s2, imu.accel_scale) as a bench calibration would give it. Uncalibrated,
//    the 20 mg biases alone would tilt the estimate by atan(0.02 sqrt 2) = 1.6 deg.
//    Yaw is unobservable without a magnetometer and is not judged.
// Timing in the VM is poor: the test asserts accounting and agreement, never latency.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/CsvTable.hpp"
#include "tests/support/ShippedFiles.hpp"
#include "tests/support/Subprocess.hpp"
#include "tests/support/VcanLink.hpp"

namespace {

using namespace std::chrono_literals;
using qrecover::testing::CsvTable;
using qrecover::testing::runProgram;
using qrecover::testing::Subprocess;
using qrecover::testing::VcanLink;

constexpr double kG = 9.80665;
constexpr double kOdrHz = 1000.0;
constexpr double kOdrErrorPpm = 100.0;  // hover.toml [imu] odr_error_ppm
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

Eigen::Quaterniond quaternionAt(const CsvTable& t, std::size_t row, std::size_t qw) {
  return Eigen::Quaterniond(t.number(row, qw), t.number(row, qw + 1), t.number(row, qw + 2),
                            t.number(row, qw + 3))
      .normalized();
}

// The tilt error: the angle between the vertical as each attitude sees it, blind to yaw.
double tiltErrorDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // The world's vertical seen from each body: R^T e3 does not depend on yaw (R = Rz(yaw) R_tilt).
  const Eigen::Vector3d za = a.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d zb = b.conjugate() * Eigen::Vector3d::UnitZ();
  return std::atan2(za.cross(zb).norm(), za.dot(zb)) * kRadToDeg;
}

TEST(ImuHoverOnSpidev, SamplesArriveAtTheOdrAndTheTiltMatchesTheTruth) {
  if (!VcanLink::available() || !std::filesystem::exists("/dev/cuse")) {
    GTEST_SKIP() << "needs vcan and /dev/cuse: run in tools/vm-run";
  }
  VcanLink link("vcimuhov0");
  const auto dir =
      std::filesystem::temp_directory_path() / ("qrecover-imu-hover-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string config = (dir / "qrecoverd.toml").string();
  const std::string socket = (dir / "control.sock").string();
  const std::string truth = (dir / "truth.csv").string();
  const std::string record = (dir / "record.csv").string();
  const double bias_m_s2[3] = {0.02 * kG, -0.02 * kG, 0.02 * kG};
  const double scale_error[3] = {0.003, -0.002, 0.004};
  {
    std::ofstream out(config);
    out << "[can]\ninterface = \"vcimuhov0\"\n[esc]\nstatus_timeout_ms = 500\n"
        << "[command]\nsocket_path = \"" << socket << "\"\ngroup = \"root\"\n"
        << qrecover::testing::shippedGuardTableToml()
        << "[imu]\nspi_device = \"/dev/spidev-qrhover-" << getpid() << "\"\n"
        << "gyro_calibration_s = 0.5\n"
        << "accel_offset_m_s2 = [" << bias_m_s2[0] << ", " << bias_m_s2[1] << ", " << bias_m_s2[2]
        << "]\n"
        << "accel_scale = [" << 1.0 / (1.0 + scale_error[0]) << ", " << 1.0 / (1.0 + scale_error[1])
        << ", " << 1.0 / (1.0 + scale_error[2]) << "]\n";
  }

  Subprocess emulator({QRECOVER_EMU_PATH, "--config", config, "--scenario",
                       QRECOVER_SCENARIOS "/hover.toml", "--duration", "60", "--truth", truth},
                      (dir / "emu.log").string());
  ASSERT_TRUE(emulator.waitForOutput("ready on", 30s)) << emulator.output();
  Subprocess daemon({QRECOVERD_PATH, "--config", config, "--record", record},
                    (dir / "daemon.log").string());
  ASSERT_TRUE(daemon.waitForOutput("running on", 20s)) << daemon.output();
  ASSERT_TRUE(daemon.waitForOutput("imu_status_changed ready", 30s)) << daemon.output();
  std::this_thread::sleep_for(6s);  // the window judged below
  const auto status = runProgram({QRECOVERCTL_PATH, "--socket", socket, "status"}, 10s);
  EXPECT_NE(status.output.find("imu=ready"), std::string::npos) << status.output;
  // The emulator first: its FIFO counts are then final while the daemon still reads.
  emulator.signal(SIGTERM);
  ASSERT_EQ(emulator.wait(20s), 0) << emulator.output();
  std::this_thread::sleep_for(200ms);
  daemon.signal(SIGTERM);
  ASSERT_EQ(daemon.wait(20s), 0) << daemon.output();

  const CsvTable rec = CsvTable::read(record);
  const CsvTable gt = CsvTable::read(truth);
  ASSERT_GT(rec.rows(), 100U) << daemon.output();
  ASSERT_GT(gt.rows(), 1000U) << emulator.output();
  const std::size_t status_col = rec.column("imu_status");
  const std::size_t sample_time = rec.column("imu_sample_time_ns");
  const std::size_t total = rec.column("imu_samples_total");
  const std::size_t lost = rec.column("imu_samples_lost");
  const std::size_t overflows = rec.column("imu_fifo_overflows");
  const std::size_t rec_qw = rec.column("qw");
  const std::size_t gt_time = gt.column("time_ns");
  const std::size_t gt_qw = gt.column("qw");

  // The window: from 1 s after the estimate became ready to the last ready record.
  std::size_t first = rec.rows();
  std::size_t last = 0;
  long long ready_ns = -1;
  for (std::size_t r = 0; r < rec.rows(); ++r) {
    if (rec.text(r, status_col) != "ready") {
      continue;
    }
    const long long t = rec.integer(r, sample_time);
    if (ready_ns < 0) {
      ready_ns = t;
    }
    if (t >= ready_ns + 1'000'000'000LL && first == rec.rows()) {
      first = r;
    }
    last = r;
  }
  ASSERT_LT(first, last) << "no ready window in the record";

  // Accounting: the samples the sensor took between the first and the last sample of the
  // window (its clock runs 100 ppm fast) all arrived, unless a counted overflow lost them.
  const double span_s =
      static_cast<double>(rec.integer(last, sample_time) - rec.integer(first, sample_time)) * 1e-9;
  const double expected = span_s * kOdrHz * (1.0 + kOdrErrorPpm * 1e-6);
  const long long received = rec.integer(last, total) - rec.integer(first, total);
  const long long lost_in_window = rec.integer(last, lost) - rec.integer(first, lost);
  const long long overflows_in_window =
      rec.integer(last, overflows) - rec.integer(first, overflows);
  std::printf("window %.3f s: expected %.1f samples, received %lld, lost to %lld overflows %lld\n",
              span_s, expected, received, overflows_in_window, lost_in_window);
  ASSERT_GT(span_s, 3.0);
  // The driver stamps the newest sample with the cycle's start; in the VM the transfer can come
  // milliseconds later, so the span is known to a few samples: 3 + 0.2 %.
  const double tolerance = 3.0 + 0.002 * expected;
  if (overflows_in_window == 0) {
    EXPECT_NEAR(static_cast<double>(received), expected, tolerance);
  } else {
    // An overflow loses what the FIFO held (counted) and what the full chip dropped (not
    // visible to the daemon): never more samples than the sensor took.
    EXPECT_LE(static_cast<double>(received + lost_in_window), expected + tolerance);
    EXPECT_GT(received + lost_in_window, 0);
  }

  // Exact accounting over the whole run, from the register model's counts: every record written
  // into the FIFO was read by the daemon, dropped by the full chip, flushed, or is still there.
  // Only the burst in flight when the emulator stopped may be missing.
  std::smatch m;
  const std::string emu_log = emulator.output();
  ASSERT_TRUE(
      std::regex_search(emu_log, m,
                        std::regex("FIFO packets written ([0-9]+), dropped \\(overflow\\) "
                                   "([0-9]+), flushed ([0-9]+), left in the FIFO ([0-9]+)")))
      << emu_log;
  const long long written = std::stoll(m[1]);
  const long long dropped = std::stoll(m[2]);
  const long long flushed = std::stoll(m[3]);
  const long long left = std::stoll(m[4]);
  const long long read_by_daemon = rec.integer(rec.rows() - 1, total);
  const long long unaccounted = written - dropped - flushed - left - read_by_daemon;
  std::printf("FIFO: written %lld = read %lld + dropped %lld + flushed %lld + left %lld + %lld\n",
              written, read_by_daemon, dropped, flushed, left, unaccounted);
  EXPECT_GE(unaccounted, 0);
  EXPECT_LE(unaccounted, 128);
  if (rec.integer(rec.rows() - 1, overflows) == 0) {
    EXPECT_EQ(dropped, 0) << "the chip dropped records but the daemon counted no overflow";
  }

  // Tilt against the truth at the newest sample's time.
  double sum_sq = 0.0;
  double worst = 0.0;
  std::size_t n = 0;
  std::size_t g = 0;
  for (std::size_t r = first; r <= last; ++r) {
    if (rec.text(r, status_col) != "ready") {
      continue;
    }
    const long long t = rec.integer(r, sample_time);
    while (g + 1 < gt.rows() && gt.integer(g + 1, gt_time) <= t) {
      ++g;
    }
    const double e = tiltErrorDeg(quaternionAt(rec, r, rec_qw), quaternionAt(gt, g, gt_qw));
    sum_sq += e * e;
    worst = std::max(worst, e);
    ++n;
  }
  const double rms = std::sqrt(sum_sq / static_cast<double>(n));
  std::printf("tilt error over %zu records: RMS %.3f deg, max %.3f deg\n", n, rms, worst);
  EXPECT_LT(rms, 1.0);
  // The truth is rolled 3 deg: an estimate stuck at level would be 3 deg off.
  EXPECT_GT(tiltErrorDeg(quaternionAt(gt, g, gt_qw), Eigen::Quaterniond::Identity()), 2.9);
  std::filesystem::remove_all(dir);
}

}  // namespace
