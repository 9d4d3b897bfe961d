#include "tools/reach/RecoverySets.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "control/from_config/ControllerFromConfig.hpp"
#include "tools/reach/GuardTableWriter.hpp"
#include "tools/reach/RecoveryProblems.hpp"

namespace qrecover::reach {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::size_t countInside(const std::vector<float>& v) {
  std::size_t n = 0;
  for (const float x : v) {
    n += x <= 0.0F ? 1U : 0U;
  }
  return n;
}

/// Nodes inside both a and b.
std::size_t countBoth(const std::vector<float>& a, const std::vector<float>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    n += a[i] <= 0.0F && b[i] <= 0.0F ? 1U : 0U;
  }
  return n;
}

}  // namespace

systems::RecoveryAxisParams recoveryAxisParams(const control::RecoveryAxisModel& m) {
  systems::RecoveryAxisParams p;
  p.attitude_gain_1_s = m.attitude_gain_1_s;
  p.rate_gain_1_s = m.rate_gain_1_s;
  p.rate_limit_rad_s = m.rate_limit_rad_s;
  p.accel_limit_rad_s2 = m.accel_limit_rad_s2;
  p.torque_error = m.torque_error;
  p.disturbance_accel_rad_s2 = m.disturbance_accel_rad_s2;
  p.hysteresis_tilt_rad = m.hysteresis_tilt_rad;
  return p;
}

RecoverySets computeRecoverySets(const config::Config& config, std::size_t threads,
                                 bool with_idling) {
  const control::RecoveryAxisModel roll = control::recoveryAxisModel(config, 0);
  const control::RecoveryAxisModel pitch = control::recoveryAxisModel(config, 1);
  if (!(roll == pitch)) {
    throw std::invalid_argument(
        "roll and pitch differ (inertia or rate gain): one table serves both axes, so they must "
        "be equal");
  }
  if (roll.horizon_s <= roll.coast_s) {
    throw std::invalid_argument("reachability.horizon_s must exceed the motor lag");
  }
  RecoverySets sets;
  const RecoveryGrid grid{static_cast<std::size_t>(roll.tilt_nodes),
                          static_cast<std::size_t>(roll.rate_nodes), roll.rate_max_rad_s};
  const RecoveryTarget target{roll.target_tilt_rad, roll.target_rate_rad_s};
  sets.target = target;
  SolverOptions options;  // WENO5, RK3, CFL 0.75, global Lax-Friedrichs
  options.threads = threads;

  auto capture =
      recoveryCapture<float>(recoveryAxisParams(roll), grid, target, roll.horizon_s - roll.coast_s);
  auto start = std::chrono::steady_clock::now();
  Solution<float> solution = solve(capture.problem, options);
  sets.captureSeconds = secondsSince(start);
  sets.captureSteps = solution.steps;
  sets.capture = solution.value;
  sets.guard = guardFromCapture(*capture.grid, solution.value, roll.coast_s);

  GuardTableInfo info{capture.system, capture.name, {}};
  for (const control::GuardParameter& p : control::recoveryGuardParameters(config)) {
    info.parameters.emplace_back(p.name, p.value);
  }
  Solution<float> table_values = solution;
  table_values.value = sets.guard;
  // The table's horizon is the configured one: the coast plus the solve.
  Problem<float> table_problem = capture.problem;
  table_problem.horizon_s = roll.horizon_s;
  sets.table = encodeGuardTable(*capture.grid, table_problem, options, table_values, info);

  const IdlingTarget idling{};
  sets.idlingBox = capture.grid->sample<float>(
      [&idling](const auto& x) { return idlingTargetLevel(x[0], x[1], idling); });
  if (with_idling) {
    auto tube = idlingReach<float>(roll.disturbance_accel_rad_s2, grid, idling,
                                   config.recovery.idling_timeout_s);
    start = std::chrono::steady_clock::now();
    sets.idlingTube = solve(tube.problem, options).value;
    sets.idlingSeconds = secondsSince(start);
  }
  sets.grid = std::move(capture.grid);
  return sets;
}

RgbImage plotRecoverySets(const RecoverySets& sets, std::size_t scale) {
  const Grid& g = *sets.grid;
  const std::size_t nt = g.nodes(0);
  const std::size_t nr = g.nodes(1);
  RgbImage image(nt * scale, nr * scale);
  auto at = [nr](const std::vector<float>& v, std::size_t i, std::size_t j) {
    return v[i * nr + j];
  };
  auto zeroLevel = [&](const std::vector<float>& v, std::size_t i, std::size_t j) {
    const bool in = at(v, i, j) <= 0.0F;
    const std::size_t in_next = (i + 1) % nt;
    return (i + 1 < nt && (at(v, in_next, j) <= 0.0F) != in) ||
           (j + 1 < nr && (at(v, i, j + 1) <= 0.0F) != in);
  };
  for (std::size_t i = 0; i < nt; ++i) {
    for (std::size_t j = 0; j < nr; ++j) {
      std::uint8_t r = 255;
      std::uint8_t gr = 255;
      std::uint8_t b = 255;
      if (at(sets.capture, i, j) <= 0.0F) {
        r = 190, gr = 215, b = 255;
      }
      if (at(sets.guard, i, j) <= 0.0F) {
        r = 120, gr = 160, b = 235;
      }
      if (!sets.idlingTube.empty() && at(sets.idlingTube, i, j) <= 0.0F) {
        r = static_cast<std::uint8_t>(r / 2 + 40), gr = static_cast<std::uint8_t>(gr / 2 + 100),
        b = static_cast<std::uint8_t>(b / 2);
      }
      if (at(sets.idlingBox, i, j) <= 0.0F) {
        r = 245, gr = 150, b = 40;
      }
      if (zeroLevel(sets.guard, i, j) || zeroLevel(sets.capture, i, j)) {
        r = 0, gr = 0, b = 0;
      }
      const double tilt = g.dimension(0).min + static_cast<double>(i) * g.dx(0);
      const double rate = g.dimension(1).min + static_cast<double>(j) * g.dx(1);
      if (recoveryTargetLevel(tilt, rate, sets.target) <= 0.0) {
        r = 220, gr = 0, b = 0;
      }
      // Rate increases upward: row 0 is +max.
      for (std::size_t dy = 0; dy < scale; ++dy) {
        for (std::size_t dx = 0; dx < scale; ++dx) {
          image.set(i * scale + dx, (nr - 1 - j) * scale + dy, r, gr, b);
        }
      }
    }
  }
  return image;
}

std::string describeRecoverySets(const RecoverySets& sets) {
  const Grid& g = *sets.grid;
  const std::size_t total = g.totalNodes();
  const std::size_t capture = countInside(sets.capture);
  const std::size_t guard = countInside(sets.guard);
  const std::size_t box = countInside(sets.idlingBox);
  const std::size_t box_in = countBoth(sets.idlingBox, sets.guard);
  // From rest (rate 0): the largest tilt from which the guard holds, both signs.
  const std::size_t nr = g.nodes(1);
  const std::size_t j0 = nr / 2;
  double from_rest_deg = 0.0;
  bool all_from_rest = true;
  for (std::size_t i = 0; i < g.nodes(0); ++i) {
    const double tilt = g.dimension(0).min + static_cast<double>(i) * g.dx(0);
    if (sets.guard[i * nr + j0] <= 0.0F) {
      from_rest_deg = std::max(from_rest_deg, std::abs(tilt) * 180.0 / kPi);
    } else {
      all_from_rest = false;
    }
  }
  char text[1024];
  int n = std::snprintf(
      text, sizeof text,
      "grid %zu x %zu = %zu nodes; capture solve %zu steps, %.2f s\n"
      "recovery capture set: %zu nodes (%.1f %% of the grid); guard set (after the coast): %zu "
      "nodes (%.1f %%)\n"
      "at rest: the guard holds %s (largest tilt %.0f deg)\n"
      "idling target set: %zu nodes, %zu inside the guard set (%.1f %%)\n",
      g.nodes(0), g.nodes(1), total, sets.captureSteps, sets.captureSeconds, capture,
      100.0 * static_cast<double>(capture) / static_cast<double>(total), guard,
      100.0 * static_cast<double>(guard) / static_cast<double>(total),
      all_from_rest ? "at every tilt" : "not at every tilt", from_rest_deg, box, box_in,
      box == 0 ? 0.0 : 100.0 * static_cast<double>(box_in) / static_cast<double>(box));
  std::string out(text, static_cast<std::size_t>(std::max(n, 0)));
  if (!sets.idlingTube.empty()) {
    const std::size_t tube = countInside(sets.idlingTube);
    const std::size_t tube_in = countBoth(sets.idlingTube, sets.guard);
    n = std::snprintf(
        text, sizeof text,
        "idling reach tube (coasting into the idling target within the timeout): "
        "%zu nodes, %zu inside the guard set (%.1f %%), %.2f s\n",
        tube, tube_in,
        tube == 0 ? 0.0 : 100.0 * static_cast<double>(tube_in) / static_cast<double>(tube),
        sets.idlingSeconds);
    out.append(text, static_cast<std::size_t>(std::max(n, 0)));
  }
  return out;
}

}  // namespace qrecover::reach
