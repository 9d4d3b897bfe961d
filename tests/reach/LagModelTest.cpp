// The motor lag in the recovery capture set. The shipped table models the lag as a
// coast of one time constant before the lag-free closed loop takes over (docs/REACHABILITY.md).
// Checked here against the model with the lag as a third state (RecoveryAxisWithLag: the
// delivered angular acceleration follows the command through the motors' first-order lag, the
// same torque error and disturbance behind it): from every other node of the table's set, with
// the motors equal (y = 0, as in IDLING, where the guard is evaluated), that model is flown
// against the worst disturbance the table itself knows (the one that raises its value fastest,
// d = sign(dG/domega) on every component) and must reach the recovery target within the
// horizon.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "config/Config.hpp"
#include "config/ShippedConfigFile.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "tools/reach/RecoverySets.hpp"
#include "tools/reach/systems/RecoveryAxisWithLag.hpp"

namespace qrecover::reach {
namespace {

using State = std::array<double, 3>;
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct LagFlights {
  int flown = 0;
  int reached = 0;
  double slowest_s = 0.0;
};

// One RK4 step of the lag model under disturbance d.
State rk4(const systems::RecoveryAxisWithLag<double>& model, const State& x,
          const std::array<double, 3>& d, double h) {
  const std::array<double, 1> u{0.0};
  const auto f = [&](const State& s) {
    State out{};
    model.f(s, u, d, out);
    return out;
  };
  const auto plus = [](const State& a, const State& b, double k) {
    return State{a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]};
  };
  const State k1 = f(x);
  const State k2 = f(plus(x, k1, h / 2.0));
  const State k3 = f(plus(x, k2, h / 2.0));
  const State k4 = f(plus(x, k3, h));
  State next{};
  for (std::size_t i = 0; i < 3; ++i) {
    next[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  next[0] = std::remainder(next[0], 2.0 * 3.14159265358979323846);
  return next;
}

// Release to the target [s] from x, or -1 if not within the horizon. The disturbance on the
// command-independent torque and the torque error is the table's worst (it raises G fastest);
// the held way inside the band is `held`.
double timeToTarget(const systems::RecoveryAxisWithLag<double>& model,
                    const control::GuardTable& table, const control::RecoveryAxisModel& m, State x,
                    double held, double dtilt, double drate) {
  constexpr double kStep = 0.25e-3;
  for (double t = 0.0; t <= m.horizon_s; t += kStep) {
    if (std::abs(x[0]) <= m.target_tilt_rad && std::abs(x[1]) <= m.target_rate_rad_s) {
      return t;
    }
    const double dg_drate =
        table.axisValue(x[0], x[1] + drate) - table.axisValue(x[0], x[1] - drate);
    // Where the rate axis ends the table says "outside": push along the tilt's gradient.
    const double push = std::abs(dg_drate) < 1e3 ? dg_drate
                                                 : table.axisValue(x[0] + dtilt, x[1]) -
                                                       table.axisValue(x[0] - dtilt, x[1]);
    const double s = push >= 0.0 ? 1.0 : -1.0;
    x = rk4(model, x, {s, s, held}, kStep);
  }
  return -1.0;
}

// From every `stride`-th node of the table's set along each axis.
LagFlights flyTheTableSet(const config::Config& config, double lag_s, std::size_t stride) {
  const control::RecoveryAxisModel m = control::recoveryAxisModel(config, 0);
  const systems::RecoveryAxisWithLag<double> model(recoveryAxisParams(m), lag_s);
  const daemon::RecoveryGuardLoad load =
      daemon::loadRecoveryGuard(config, qrecover::config::shippedConfigFile());
  EXPECT_TRUE(load.table) << load.error;
  LagFlights flights;
  if (!load.table) {
    return flights;
  }
  const control::GuardTable& table = *load.table;
  const double dtilt = table.tiltAt(1) - table.tiltAt(0);
  const double drate = table.rateAt(1) - table.rateAt(0);
  for (std::size_t i = 0; i < table.tiltNodes(); i += stride) {
    for (std::size_t j = 0; j < table.rateNodes(); j += stride) {
      const State x{table.tiltAt(i), table.rateAt(j), 0.0};
      if (table.axisValue(x[0], x[1]) > 0.0) {
        continue;
      }
      ++flights.flown;
      // Inside the sign-hysteresis band the controller holds the way it turned before, unknown
      // here: both ways are flown, each held for the whole flight (the 2-D model lets its
      // disturbance pick the way anew at every instant, which the controller never does).
      double slowest = 0.0;
      bool both = true;
      for (const double held : {1.0, -1.0}) {
        const double t = timeToTarget(model, table, m, {x[0], x[1], 0.0}, held, dtilt, drate);
        both = both && t >= 0.0;
        slowest = std::max(slowest, t);
        if (t < 0.0 && std::getenv("QRECOVER_LAG_MISSES") != nullptr) {
          std::printf("missed from %.1f deg, %.1f deg/s (held %+.0f)\n", x[0] * kRadToDeg,
                      x[1] * kRadToDeg, held);
        }
      }
      if (both) {
        ++flights.reached;
        flights.slowest_s = std::max(flights.slowest_s, slowest);
      }
    }
  }
  return flights;
}

TEST(LagModel, TheLagAsAThirdStateReachesTheTargetFromTheTablesSet) {
  const config::Config config = config::defaults();
  const double lag_s = control::recoveryAxisModel(config, 0).coast_s;
  const LagFlights f = flyTheTableSet(config, lag_s, 2);
  std::printf(
      "motor lag as a third state (tau = %.3f s), worst-case disturbance of the table: %d of %d "
      "states of the table's set reached the target within the horizon, slowest %.3f s\n",
      lag_s, f.reached, f.flown, f.slowest_s);
  EXPECT_GT(f.flown, 8000);
  EXPECT_EQ(f.reached, f.flown);
}

// The check can fail: with motors four times slower than the table assumes, states of its set
// miss the target.
TEST(LagModel, MotorsFarSlowerThanTheTableAssumesMissFromSomeStates) {
  const config::Config config = config::defaults();
  const double lag_s = 4.0 * control::recoveryAxisModel(config, 0).coast_s;
  const LagFlights f = flyTheTableSet(config, lag_s, 6);
  std::printf("motor lag %.3f s: %d of %d states reached the target\n", lag_s, f.reached, f.flown);
  EXPECT_LT(f.reached, f.flown);
}

}  // namespace
}  // namespace qrecover::reach
