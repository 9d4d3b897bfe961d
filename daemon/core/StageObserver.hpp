#pragma once
// An optional watcher of the loop's stages, for the loop benchmark (tools/bench_results/
// LoopBench): the core tells it each time a stage of step() has ended, and the observer, which
// owns the clock, attributes the time since the previous call to that stage. The core reads no
// clock for it and stays pure; without an observer (the daemon, the tests) each call point is one
// predictable branch on a null pointer.
#include <cstddef>
#include <cstdint>

namespace qrecover::daemon {

/// The stages of one cycle, in the order they run (LoopCore.hpp, ImuPipeline.hpp). The IMU's
/// driver, estimator and detector repeat once per sample of the cycle.
enum class LoopStage : std::uint8_t {
  kShellReport,  ///< the shell's counters, an overrun event
  kImuDriver,    ///< Icm42688Driver::poll (SPI transfers, FIFO parse) and the IMU's status
  kEstimator,    ///< mounting and attitude estimator (or the gyro bias window), per sample
  kDetector,     ///< collision detector, per sample
  kCommands,     ///< the operator's commands from the ring
  kEscReceive,   ///< EscLink::poll: CAN receive and DroneCAN decode of the ESCs' telemetry
  kVehicle,      ///< ESC monitor, battery, vehicle state machine, resume
  kModes,        ///< FlightModes (the hybrid automaton, its guard)
  kController,   ///< the controller by mode: attitude, rate, allocation, motor model
  kCanSend,      ///< RawCommand and broadcasts: DroneCAN encode and CAN send
  kRecord,       ///< the CycleRecord into the ring
};
inline constexpr std::size_t kLoopStageCount = 11;

class StageObserver {
 public:
  /// `stage` has ended: everything since the previous call belongs to it.
  virtual void stageEnded(LoopStage stage) noexcept = 0;

 protected:
  ~StageObserver() = default;
};

/// One call point: nothing without an observer.
inline void markStage(StageObserver* observer, LoopStage stage) noexcept {
  if (observer != nullptr) [[unlikely]] {
    observer->stageEnded(stage);
  }
}

}  // namespace qrecover::daemon
