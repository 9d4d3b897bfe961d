#pragma once
// The loop core on a deterministic bench: a manual clock, the in-process CAN bus, the real
// EscLink, four FakeEscs, the command ring, and a port that watches what the daemon sends.
#include <array>
#include <cstdint>
#include <optional>

#include "can/esc/EscLink.hpp"
#include "can/esc/EscLinkFromConfig.hpp"
#include "can/memory/MemoryCanBus.hpp"
#include "config/Config.hpp"
#include "daemon/core/LoopCore.hpp"
#include "daemon/core/Ports.hpp"
#include "daemon/rt/SpscRing.hpp"
#include "tests/core/FakeEsc.hpp"
#include "tests/core/ReadyImu.hpp"

namespace qrecover::daemon::test {

/// The configuration the benches run: the shipped defaults, but with motors on permuted
/// RawCommand slots so that a command reaching the wrong ESC shows, and the hover thrust fixed at
/// the config's (min = max ratio 1): the benches' IMUs read rest whatever the motors do, a vehicle
/// held on the bench, where the learnt hover thrust is unobservable.
inline config::Config benchConfig() {
  config::Config config = config::defaults();
  config.esc.esc_index = {2, 0, 3, 1};
  config.control.hover_thrust_min_ratio = 1.0;
  config.control.hover_thrust_max_ratio = 1.0;
  return config;
}

/// Sends RawCommand from another node: a second master on the bus.
class ForeignMaster {
 public:
  static constexpr std::uint8_t kNodeId = 99;
  explicit ForeignMaster(can::CanTransport& port) noexcept : port_(port) {}
  void sendRawCommand() noexcept {
    dronecan::RawCommand raw;
    raw.count = 4;
    std::array<can::CanFrame, 1> frames{};
    if (dronecan::encodeFrames(raw, 0, kNodeId, tid_, frames) == 1) {
      (void)port_.send(frames[0]);
    }
    tid_ = dronecan::nextTransferId(tid_);
  }

 private:
  can::CanTransport& port_;
  std::uint8_t tid_ = 0;
};

/// The loop core's settings on the bench: the configuration's, but without the listen window
/// (the bench's bus is the core's own), unless `listen_first`.
inline LoopCoreConfig benchCoreConfig(const config::Config& config, bool listen_first) {
  LoopCoreConfig core = loopCoreConfigFrom(config);
  if (!listen_first) {
    core.listen_ns = 0;
    core.resume_listen_ns = 0;
  }
  return core;
}

/// Imu: ReadyImu (ready from the first cycle) or ModelImu (the real ImuPipeline over the
/// ICM-42688-P register model); either is built from the configuration.
template <class Sink, class Imu = ReadyImu>
class LoopHarness {
 public:
  static constexpr std::int64_t kStartNs = 5 * kS;  // not 0: a stamp of 0 means "none"
  static constexpr std::int64_t kPeriodNs = kMs;    // loop.rate_hz 1000

  explicit LoopHarness(const config::Config& config = benchConfig(), bool listen_first = false)
      : config_(config),
        clock_(kStartNs),
        core_port_(bus_.addPort()),
        link_(core_port_, can::escLinkConfigFrom(config)),
        escs_{makeEsc(0), makeEsc(1), makeEsc(2), makeEsc(3)},
        foreign_(bus_.addPort()),
        imu_(config),
        core_(benchCoreConfig(config, listen_first), clock_, imu_, link_, commands_, sink_) {
    bus_.setTime(clock_.nowNs());
  }

  /// One loop period: the ESCs act at this instant, then the core steps, then time moves on.
  void step() noexcept {
    bus_.setTime(clock_.nowNs());
    for (FakeEsc& esc : escs_) {
      esc.step(clock_.nowNs());
    }
    core_.step();
    clock_.advance(kPeriodNs);
  }
  void steps(std::int64_t count) noexcept {
    for (std::int64_t i = 0; i < count; ++i) {
      step();
    }
  }

  bool push(const Command& command) noexcept { return commands_.tryPush(command); }
  bool send(CommandKind kind, std::uint32_t request_id = 0) noexcept {
    return commands_.tryPush(Command{.kind = kind, .request_id = request_id});
  }
  bool sendSetpoint(float thrust, std::uint32_t request_id = 0) noexcept {
    return commands_.tryPush(Command{.kind = CommandKind::kSetpoint,
                                     .request_id = request_id,
                                     .attitude_wxyz = {1.0F, 0.0F, 0.0F, 0.0F},
                                     .collective_thrust = thrust});
  }

  can::MemoryCanBus& bus() noexcept { return bus_; }
  ManualClock& clock() noexcept { return clock_; }
  can::EscLink& link() noexcept { return link_; }
  FakeEsc& esc(std::size_t motor) noexcept { return escs_[motor]; }
  ForeignMaster& foreign() noexcept { return foreign_; }
  Imu& imu() noexcept { return imu_; }
  LoopCore& core() noexcept { return core_; }
  Sink& sink() noexcept { return sink_; }
  const config::Config& config() const noexcept { return config_; }

 private:
  FakeEsc makeEsc(std::size_t motor) {
    return FakeEsc(bus_.addPort(), static_cast<std::uint8_t>(config_.esc.node_ids[motor]),
                   static_cast<std::uint8_t>(config_.esc.esc_index[motor]),
                   static_cast<std::uint8_t>(config_.can.node_id), kStartNs);
  }

  config::Config config_;
  can::MemoryCanBus bus_{16};
  ManualClock clock_;
  can::MemoryCanBus::Port& core_port_;
  can::EscLink link_;
  std::array<FakeEsc, 4> escs_;
  ForeignMaster foreign_;
  rt::SpscRing<Command> commands_{64};
  Imu imu_;
  Sink sink_;
  LoopCore core_;
};

}  // namespace qrecover::daemon::test
