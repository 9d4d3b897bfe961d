// qrecover-gbench: the pure steps of the loop under Google Benchmark (Debian libbenchmark-dev),
// one benchmark per step the 1 kHz cycle runs. tools/qrecover-bench runs it with
// --benchmark_out=FILE --benchmark_out_format=json and records the figures through
// `qrecover-results import-gbench` (benchmark "gbench_pure_steps" in bench/results.json).
//
// The inputs (a tumbling attitude, noisy samples) are made before the timed loop, and cycled
// through so that no branch predictor learns one input.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "can/dronecan/EscStatus.hpp"
#include "can/dronecan/MessageCodec.hpp"
#include "can/dronecan/RawCommand.hpp"
#include "can/dronecan/Reassembler.hpp"
#include "config/Config.hpp"
#include "config/ShippedConfigFile.hpp"
#include "control/AttitudeThrustController.hpp"
#include "control/FlightModes.hpp"
#include "control/ThrustAllocation.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "estimation/AttitudeEstimator.hpp"
#include "estimation/CollisionDetector.hpp"
#include "estimation/HoverThrustEstimator.hpp"
#include "spi/icm42688/FifoPacket.hpp"
#include "tools/bench_results/MotionInputs.hpp"

namespace {

using namespace qrecover;

constexpr std::size_t kInputs = 4096;  // a power of two: k & (kInputs - 1)
constexpr std::int64_t kPeriodNs = 1'000'000;

using Input = bench::MotionInput;

/// The tumble after a hit (detector, modes, controller, guard).
const std::vector<Input>& inputs() {
  static const std::vector<Input> table = bench::makeMotionInputs(kInputs, 7, bench::kTumbleRates);
  return table;
}

const control::ReachabilityGuard& shippedGuard() {
  static const daemon::RecoveryGuardLoad load =
      daemon::loadRecoveryGuard(config::defaults(), qrecover::config::shippedConfigFile());
  if (!load.table) {
    static const control::NoGuard none{};
    return none;
  }
  return *load.table;
}

// Steady flight, so that the accelerometer is fused (a tumble gates it off).
void estimatorStep(benchmark::State& state) {
  static const std::vector<Input> in = bench::makeMotionInputs(kInputs, 8, bench::kSteadyRates);
  estimation::AttitudeEstimator estimator;
  std::uint64_t k = 0;
  for (auto _ : state) {
    estimation::ImuSample sample = in[k & (kInputs - 1)].sample;
    sample.time_ns = static_cast<std::int64_t>(++k) * kPeriodNs;
    benchmark::DoNotOptimize(estimator.update(sample, false));
  }
}
BENCHMARK(estimatorStep);

// In flight with the drag model (the daemon's default): the tilt corrected from the velocity the
// rotor drag measures (RotorDragObserver). Hover with noise, as the model sees flight: a body
// turning under a specific force that stays level (the inputs above) is no flight it explains.
void estimatorStepDragAided(benchmark::State& state) {
  static const std::vector<estimation::ImuSample> in = [] {
    std::mt19937_64 rng(8);
    std::normal_distribution<double> noise(0.0, 0.05);
    std::vector<estimation::ImuSample> table(kInputs);
    for (estimation::ImuSample& s : table) {
      s.accel_m_s2 = {noise(rng), noise(rng), -estimation::kGravity_m_s2 + noise(rng)};
      s.gyro_rad_s = {noise(rng), noise(rng), noise(rng)};
    }
    return table;
  }();
  estimation::AttitudeEstimatorConfig config;
  config.drag.drag_per_s = 0.23;
  config.drag.quadratic_drag_per_m = 0.019;
  estimation::AttitudeEstimator estimator(config);
  estimator.reset(Eigen::Quaterniond::Identity());
  estimator.setExpectedThrust(5.26);  // hover: in flight
  std::uint64_t k = 0;
  const auto step = [&] {
    estimation::ImuSample sample = in[k & (kInputs - 1)];
    sample.time_ns = static_cast<std::int64_t>(++k) * kPeriodNs;
    return estimator.update(sample, false).drag_aided;
  };
  bool aided = true;
  for (int i = 0; i < 100; ++i) {
    aided = step();  // past the first sample, which only sets the time reference
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(aided = step() && aided);
  }
  if (!aided) {
    state.SkipWithError("the drag model was not the path timed");
  }
}
BENCHMARK(estimatorStepDragAided);

void detectorStep(benchmark::State& state) {
  const auto& in = inputs();
  estimation::CollisionDetector detector;
  std::uint64_t k = 0;
  for (auto _ : state) {
    Input x = in[k & (kInputs - 1)];
    x.sample.time_ns = static_cast<std::int64_t>(++k) * kPeriodNs;
    benchmark::DoNotOptimize(detector.update(x.sample, x.q, x.rate, 5.26));
  }
}
BENCHMARK(detectorStep);

void modeLogicStep(benchmark::State& state) {
  const auto& in = inputs();
  control::FlightModes modes({}, shippedGuard());
  std::uint64_t k = 0;
  for (auto _ : state) {
    const Input& x = in[k & (kInputs - 1)];
    const bool hit = (k & (kInputs - 1)) == 0;  // a collision every 4096 steps: every mode runs
    ++k;
    benchmark::DoNotOptimize(modes.step({.now_ns = static_cast<std::int64_t>(k) * kPeriodNs,
                                         .collision_detected = hit,
                                         .contact_active = hit,
                                         .strong_collision = true,
                                         .state = control::tiltCoordinates(x.q, x.rate)}));
  }
}
BENCHMARK(modeLogicStep);

/// The controller step in one profile over `in`, cycled.
void controllerSteps(benchmark::State& state, const std::vector<Input>& in,
                     control::ControlProfile profile) {
  control::AttitudeThrustController controller;
  std::uint64_t k = 0;
  for (auto _ : state) {
    const Input& x = in[k++ & (kInputs - 1)];
    benchmark::DoNotOptimize(controller.step({.q_world_from_body = x.q,
                                              .rate_rad_s = x.rate,
                                              .q_setpoint = Eigen::Quaterniond::Identity(),
                                              .collective_thrust_n = 5.26,
                                              .battery_voltage_v = 15.8,
                                              .dt_s = 1e-3,
                                              .profile = profile}));
  }
}

void recoveryControllerStep(benchmark::State& state) {
  controllerSteps(state, inputs(), control::ControlProfile::kRecovery);
}
BENCHMARK(recoveryControllerStep);

// NORMAL flight: the same step with the rate integral learning (the recovery profile holds it).
void normalControllerStep(benchmark::State& state) {
  static const std::vector<Input> in = bench::makeMotionInputs(kInputs, 9, bench::kSteadyRates);
  controllerSteps(state, in, control::ControlProfile::kNormal);
}
BENCHMARK(normalControllerStep);

// One cycle of the hover-thrust estimator: predict and update on a noisy thrust-axis reading.
void hoverThrustEstimatorStep(benchmark::State& state) {
  const auto& in = inputs();
  estimation::HoverThrustEstimator estimator;
  std::uint64_t k = 0;
  for (auto _ : state) {
    const Input& x = in[k++ & (kInputs - 1)];
    estimator.predict(1e-3);
    benchmark::DoNotOptimize(estimator.update(5.26, -x.sample.accel_m_s2.z()));
  }
}
BENCHMARK(hoverThrustEstimatorStep);

void allocation(benchmark::State& state) {
  const config::Config cfg = config::defaults();
  const control::ThrustAllocator allocator(
      {cfg.airframe.arm_length_m, cfg.airframe.yaw_torque_per_thrust_m});
  const control::ThrustLimits limits{0.05, cfg.airframe.max_thrust_per_motor_n};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> torque(-0.3, 0.3);
  std::vector<Eigen::Vector3d> torques(kInputs);
  for (auto& t : torques) {
    t = Eigen::Vector3d(torque(rng), torque(rng), 0.1 * torque(rng));
  }
  std::uint64_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(allocator.allocate(torques[k++ & (kInputs - 1)], 5.26, limits, true));
  }
}
BENCHMARK(allocation);

void guardLookup(benchmark::State& state) {
  const auto& in = inputs();
  std::vector<control::GuardState> states;
  for (const Input& x : in) {
    states.push_back(control::tiltCoordinates(x.q, x.rate));
  }
  const control::ReachabilityGuard& guard = shippedGuard();
  std::uint64_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(guard.value(states[k++ & (kInputs - 1)]));
  }
}
BENCHMARK(guardLookup);

void dronecanRawCommandEncode(benchmark::State& state) {
  dronecan::RawCommand command;
  command.count = 4;
  std::array<can::CanFrame, dronecan::kMaxFramesOf<dronecan::RawCommand>> frames{};
  std::uint8_t transfer_id = 0;
  for (auto _ : state) {
    command.cmd[transfer_id & 3U] = static_cast<std::int16_t>(transfer_id * 100);
    benchmark::DoNotOptimize(dronecan::encodeFrames(command, 0, 10, transfer_id, frames));
    transfer_id = static_cast<std::uint8_t>((transfer_id + 1) & 31U);
  }
}
BENCHMARK(dronecanRawCommandEncode);

// One esc.Status transfer (14 bytes: two frames) from the wire to the message: reassembly, CRC,
// decode, as EscLink::poll does for each ESC.
void dronecanEscStatusDecode(benchmark::State& state) {
  constexpr std::size_t kFrames = dronecan::kMaxFramesOf<dronecan::EscStatus>;
  std::array<std::array<can::CanFrame, kFrames>, 32> transfers{};
  std::array<std::size_t, 32> counts{};
  for (std::uint8_t id = 0; id < 32; ++id) {
    const dronecan::EscStatus status{.error_count = id,
                                     .voltage_v = 15.8F,
                                     .current_a = 3.2F,
                                     .temperature_k = 310.0F,
                                     .rpm = 12000 + id,
                                     .power_rating_pct = 40,
                                     .esc_index = 1};
    counts[id] = dronecan::encodeFrames(status, 16, 21, id, transfers[id]);
  }
  dronecan::Reassembler reassembler;
  (void)reassembler.registerType(dronecan::EscStatus::kDescriptor);
  std::int64_t now_ns = 0;
  std::uint64_t k = 0;
  for (auto _ : state) {
    const std::size_t id = k++ & 31U;
    now_ns += 250'000;
    for (std::size_t f = 0; f < counts[id]; ++f) {
      can::CanFrame frame = transfers[id][f];
      frame.timestamp_ns = now_ns;
      const dronecan::RxResult result = reassembler.accept(frame);
      if (result.outcome == dronecan::RxOutcome::kTransferComplete) {
        benchmark::DoNotOptimize(dronecan::decodeAs<dronecan::EscStatus>(result.transfer));
      }
    }
  }
  if (reassembler.stats().frames == 0) {
    state.SkipWithError("no frame accepted");
  }
}
BENCHMARK(dronecanEscStatusDecode);

// One FIFO record (packet 3, 16 bytes) parsed as the driver does: decode, header and sample checks.
void imuFifoParse(benchmark::State& state) {
  namespace icm = spi::icm42688;
  std::array<std::array<std::uint8_t, icm::kPacket3Bytes>, 64> records{};
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> raw(-20000, 20000);
  for (std::size_t i = 0; i < records.size(); ++i) {
    icm::FifoPacket3 packet;
    for (std::size_t a = 0; a < 3; ++a) {
      packet.accel[a] = static_cast<std::int16_t>(raw(rng));
      packet.gyro[a] = static_cast<std::int16_t>(raw(rng));
    }
    packet.timestamp_us = static_cast<std::uint16_t>(i * 1000);
    icm::encodeFifoPacket3(packet, records[i]);
  }
  std::uint64_t k = 0;
  for (auto _ : state) {
    const icm::FifoPacket3 packet = icm::decodeFifoPacket3(records[k++ & 63U]);
    benchmark::DoNotOptimize(icm::isValidPacket3Header(packet.header) &&
                             !icm::hasInvalidSample(packet));
    benchmark::DoNotOptimize(packet);
  }
}
BENCHMARK(imuFifoParse);

}  // namespace

BENCHMARK_MAIN();
