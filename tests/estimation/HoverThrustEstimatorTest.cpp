// The hover-thrust estimator on synthetic measurements: it learns a heavier and a lighter vehicle
// and weaker motors within its time constant, stays put where the measurement says nothing (on
// the ground), rides over spikes, and keeps to its bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimation/HoverThrustEstimator.hpp"

namespace qrecover::estimation {
namespace {

constexpr double kG = 9.80665;
constexpr double kDt = 0.001;
constexpr double kNominalHoverN = 0.536 * kG;

/// Hovering a vehicle of mass_ratio times the configured mass with motors of thrust efficiency
/// `efficiency` for `seconds`, under the estimator's own collective; noise sigma [m/s^2].
void fly(HoverThrustEstimator& estimator, double mass_ratio, double efficiency, double seconds,
         double noise_m_s2, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, noise_m_s2);
  for (int i = 0; i < static_cast<int>(seconds / kDt); ++i) {
    const double model_thrust_n = estimator.hoverThrustN();
    const double specific_force = efficiency * model_thrust_n / (mass_ratio * 0.536) + noise(rng);
    estimator.predict(kDt);
    estimator.update(model_thrust_n, specific_force);
  }
}

TEST(HoverThrustEstimator, StartsAtTheConfiguredVehicle) {
  const HoverThrustEstimator estimator;
  EXPECT_DOUBLE_EQ(estimator.ratio(), 1.0);
  EXPECT_DOUBLE_EQ(estimator.hoverThrustN(), kNominalHoverN);
}

TEST(HoverThrustEstimator, LearnsMassAndWeakMotorsWithinItsTimeConstant) {
  // +20 %, -20 % mass; motors at 90 % with the nominal mass; vibration of 0.5 m/s^2 rms.
  struct Case {
    double mass_ratio;
    double efficiency;
  };
  for (const Case c : {Case{1.2, 1.0}, Case{0.8, 1.0}, Case{1.0, 0.9}, Case{1.2, 0.95}}) {
    HoverThrustEstimator estimator;
    std::mt19937_64 rng(7);
    const double truth = c.mass_ratio / c.efficiency;
    fly(estimator, c.mass_ratio, c.efficiency, 0.3, 0.5, rng);
    EXPECT_NEAR(estimator.ratio(), truth, 0.02 * truth) << "after 0.3 s, mass " << c.mass_ratio;
    fly(estimator, c.mass_ratio, c.efficiency, 2.0, 0.5, rng);
    EXPECT_NEAR(estimator.ratio(), truth, 0.01 * truth) << "after 2.3 s, mass " << c.mass_ratio;
    EXPECT_LT(estimator.ratioStd(), 0.01);
  }
}

TEST(HoverThrustEstimator, FollowsADriftAfterConverging) {
  // Converged on the configured vehicle, then 10 % heavier at once (a payload picked up): the
  // filter's steady gain still follows within about a second.
  HoverThrustEstimator estimator;
  std::mt19937_64 rng(3);
  fly(estimator, 1.0, 1.0, 5.0, 0.5, rng);
  fly(estimator, 1.1, 1.0, 1.0, 0.5, rng);
  EXPECT_NEAR(estimator.ratio(), 1.1, 0.01);
}

TEST(HoverThrustEstimator, HeldOnTheGroundItLearnsNothingBelowItsThrustShare) {
  // Idle on the ground: the accelerometer reads g whatever the thrust; below half the hover
  // thrust nothing is learnt.
  HoverThrustEstimator estimator;
  for (int i = 0; i < 2000; ++i) {
    estimator.predict(kDt);
    EXPECT_FALSE(estimator.update(0.2 * kNominalHoverN, kG));
  }
  EXPECT_DOUBLE_EQ(estimator.ratio(), 1.0);
}

TEST(HoverThrustEstimator, ASpikeMovesItByTheGateOnly) {
  HoverThrustEstimator estimator;
  std::mt19937_64 rng(5);
  fly(estimator, 1.0, 1.0, 2.0, 0.5, rng);
  const double before = estimator.ratio();
  // A 20 g bump along the thrust axis for 3 samples.
  for (int i = 0; i < 3; ++i) {
    estimator.predict(kDt);
    estimator.update(kNominalHoverN, 20.0 * kG);
  }
  EXPECT_NEAR(estimator.ratio(), before, 0.01);
}

TEST(HoverThrustEstimator, KeepsToItsBoundsAndRejectsNonFinite) {
  HoverThrustEstimatorParams params;
  params.min_ratio = 0.7;
  params.max_ratio = 1.3;
  HoverThrustEstimator heavy(params);
  std::mt19937_64 rng(1);
  fly(heavy, 2.0, 1.0, 2.0, 0.0, rng);
  EXPECT_NEAR(heavy.ratio(), 1.3, 1e-12);
  HoverThrustEstimator light(params);
  fly(light, 0.3, 1.0, 2.0, 0.0, rng);
  EXPECT_NEAR(light.ratio(), 0.7, 1e-12);
  EXPECT_FALSE(light.update(kNominalHoverN, std::nan("")));
  EXPECT_FALSE(light.update(std::nan(""), kG));
  EXPECT_NEAR(light.ratio(), 0.7, 1e-12);
  light.reset();
  EXPECT_DOUBLE_EQ(light.ratio(), 1.0);
}

}  // namespace
}  // namespace qrecover::estimation
