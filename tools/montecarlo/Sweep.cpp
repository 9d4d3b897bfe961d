#include "tools/montecarlo/Sweep.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#include "tools/sim/Experiment.hpp"

namespace qrecover::montecarlo {

RunOutcome flyCollision(const EnvelopeSample& sample, bool recovery_enabled) {
  sim::ExperimentSpec spec;
  spec.config = strategyConfig(recovery_enabled);
  spec.scenario = collisionScenario(sample);
  const sim::ExperimentResult r = sim::runExperiment(spec);
  RunOutcome out;
  out.armed = r.armed;
  out.impact = r.impact;
  out.impact_s = r.impact_s;
  out.recovered = r.recovered;
  out.crashed = r.crashed;
  out.time_to_target_s = r.time_to_target_s;
  out.altitude_lost_m = r.altitude_lost_m;
  out.peak_tilt_deg = r.peak_tilt_deg;
  out.peak_rate_deg_s = r.peak_rate_deg_s;
  out.wall_contacts = r.wall_contacts;
  out.end_tilt_deg = r.end_tilt_deg;
  out.end_rate_deg_s = r.end_rate_deg_s;
  out.modes = r.modeSequence();
  for (const sim::ModeStep& step : r.modes) {
    if (step.to != control::FlightMode::kCollision) {
      continue;
    }
    if (step.time_s < 0.0 || !r.impact) {
      out.early_alarm = true;
    } else if (!out.detected) {
      out.detected = true;
      out.detection_delay_s = step.time_s;
    }
  }
  return out;
}

FreeAirResult flyFreeAir(const EnvelopeSample& sample) {
  FreeAirSpec spec;
  spec.config = strategyConfig(true);
  spec.scenario = freeAirScenario(sample);
  return runFreeAir(spec);
}

void parallelFor(std::size_t count, unsigned threads, const std::function<void(std::size_t)>& job) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto worker = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= count) {
        return;
      }
      try {
        job(i);
      } catch (...) {
        const std::lock_guard lock(error_mutex);
        if (!error) {
          error = std::current_exception();
        }
        next.store(count);  // stop handing out work
        return;
      }
    }
  };
  const unsigned n = std::max(1U, std::min<unsigned>(threads, static_cast<unsigned>(count)));
  std::vector<std::thread> pool;
  pool.reserve(n);
  for (unsigned t = 0; t < n; ++t) {
    pool.emplace_back(worker);
  }
  for (std::thread& t : pool) {
    t.join();
  }
  if (error) {
    std::rethrow_exception(error);
  }
}

SweepResult runSweep(const SweepSpec& spec) {
  SweepResult result;
  for (std::size_t i = 0; i < spec.runs; ++i) {
    if (spec.shard.owns(i)) {
      result.collisions.emplace_back().sample =
          drawSample(spec.seed, Stream::kCollision, i, spec.ranges);
    }
  }
  for (std::size_t i = 0; i < spec.free_air_runs; ++i) {
    if (spec.shard.owns(i)) {
      result.free_air.emplace_back().sample =
          drawSample(spec.seed, Stream::kFreeAir, i, spec.ranges);
    }
  }
  // Job j: collision sample j / 2 with the strategy (even j) or the baseline (odd j), then the
  // free-air runs. Each job writes its own slot only.
  const std::size_t collision_jobs = 2 * result.collisions.size();
  const std::size_t total = collision_jobs + result.free_air.size();
  std::mutex progress_mutex;
  std::size_t done = 0;
  parallelFor(total, spec.threads, [&](std::size_t j) {
    if (j < collision_jobs) {
      SampleRuns& runs = result.collisions[j / 2];
      if (j % 2 == 0) {
        runs.recovery = flyCollision(runs.sample, true);
      } else {
        runs.baseline = flyCollision(runs.sample, false);
      }
    } else {
      FreeAirRun& run = result.free_air[j - collision_jobs];
      run.result = flyFreeAir(run.sample);
    }
    if (spec.progress) {
      const std::lock_guard lock(progress_mutex);
      spec.progress(++done, total);
    }
  });
  return result;
}

}  // namespace qrecover::montecarlo
