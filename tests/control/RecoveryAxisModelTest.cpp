// The recovery-axis model's version follows the model: the model evaluated on fixed states must
// give the fingerprint of its last revision (control/RecoveryAxisModel.hpp). A change of the
// equations changes the fingerprint and fails here until a revision with a new version is
// appended, so that the daemon refuses the tables of the old model.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>

#include "control/GuardTableFormat.hpp"
#include "control/RecoveryAxisModel.hpp"

namespace qrecover::control {
namespace {

// Fixed constants, a torque bound included so that every term of the model counts.
constexpr RecoveryAxisParams kFixedParams{.attitude_gain_1_s = 8.0,
                                          .rate_gain_1_s = 20.0,
                                          .rate_limit_rad_s = 17.4533,
                                          .accel_limit_rad_s2 = 1095.0,
                                          .torque_error = 0.3,
                                          .disturbance_accel_rad_s2 = 40.0,
                                          .hysteresis_tilt_rad = 2.94};
// Tilts inside and outside the hysteresis band, rates that saturate the rate and torque limits.
constexpr std::array kTilts = {-3.1, -2.96, -1.0, -0.2, 0.0, 0.05, 0.5, 1.5, 2.95, 3.1};
constexpr std::array kRates = {-40.0, -5.0, 0.0, 0.3, 5.0, 40.0};

// FNV-1a of the model's outputs in micro-units: robust to the last bits of sin on another CPU.
std::uint64_t fingerprint(const RecoveryAxisDynamics<double>& model) {
  std::uint64_t hash = kFnv1a64Basis;
  const auto add = [&hash](double value) {
    const std::int64_t micro = std::llround(value * 1e6);
    hash = fnv1a64(&micro, sizeof micro, hash);
  };
  for (const double theta : kTilts) {
    for (const double omega : kRates) {
      const std::array<double, 2> gains = model.disturbanceGains(theta, omega);
      add(model.commandedAcceleration(theta, omega));
      add(model.acceleration(theta, omega));
      add(gains[0]);
      add(gains[1]);
    }
  }
  return hash;
}

TEST(RecoveryAxisModel, FingerprintIsTheLastRevisions) {
  const std::uint64_t now = fingerprint(RecoveryAxisDynamics<double>(kFixedParams));
  EXPECT_EQ(now, kRecoveryAxisModelRevisions.back().fingerprint)
      << "the recovery-axis model changed: append a revision with a new version and fingerprint 0x"
      << std::hex << now << " to kRecoveryAxisModelRevisions (control/RecoveryAxisModel.hpp)";
}

TEST(RecoveryAxisModel, EveryRevisionHasANewVersionAndFingerprint) {
  for (std::size_t i = 1; i < kRecoveryAxisModelRevisions.size(); ++i) {
    EXPECT_GT(kRecoveryAxisModelRevisions[i].version, kRecoveryAxisModelRevisions[i - 1].version);
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_NE(kRecoveryAxisModelRevisions[i].fingerprint,
                kRecoveryAxisModelRevisions[j].fingerprint);
    }
  }
  EXPECT_EQ(kRecoveryAxisModelVersion, kRecoveryAxisModelRevisions.back().version);
}

// The band: the held way's centre is a zero setpoint, its half range the controller's rate.
TEST(RecoveryAxisModel, InsideTheBandTheWayIsHeld) {
  const RecoveryAxisDynamics<double> model(kFixedParams);
  EXPECT_DOUBLE_EQ(model.acceleration(3.0, 1.0), -20.0);
  EXPECT_DOUBLE_EQ(model.disturbanceGains(3.0, 1.0)[1], 20.0 * 2.0 * 8.0 * std::sin(1.5));
  EXPECT_DOUBLE_EQ(model.disturbanceGains(1.0, 1.0)[1], 0.0);
}

}  // namespace
}  // namespace qrecover::control
