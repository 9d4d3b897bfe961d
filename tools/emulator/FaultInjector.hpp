#pragma once
// Plays a scenario's [[faults.event]] script on the emulated parts: the ESCs (silent, errors,
// reboot), the plant's motors (a thrust loss: a propeller chipped in a hit), the ICM-42688-P
// register model (WHO_AM_I, frozen data, bad FIFO headers, failed transfers, overflow, clipping,
// invalid samples), and through FaultHooks the CAN bus (error frames, the interface down and up, a
// flood) and the daemon's own side (the operator's setpoint stream, the loop's schedule), each at
// its time after the release. The same injector runs in qrecover-emu (real time, over vcan and
// spidev) and in the in-process simulation (tools/sim), so a fault scenario means the same thing on
// the bench and in the deterministic tests.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tools/emulator/EscBank.hpp"
#include "tools/emulator/imu/Icm42688Model.hpp"
#include "tools/plant/Quadrotor.hpp"
#include "tools/plant/Scenario.hpp"

namespace qrecover::emu {

/// What a fault script does beyond the vehicle's parts. qrecover-emu plays the CAN faults on the
/// kernel's interface; the in-process simulation plays all of them on its bus and its loop.
class FaultHooks {
 public:
  virtual ~FaultHooks() = default;
  /// The CAN faults; false when this host cannot play them (the injector then says so).
  virtual bool canErrorFrames(int count) noexcept = 0;
  virtual bool canLink(bool up) noexcept = 0;
  /// A flood of `duration_ns` from now.
  virtual bool canFlood(std::int64_t duration_ns) noexcept = 0;
  /// The daemon's side: false where the daemon runs as its own process (qrecover-emu), whose
  /// setpoints come from qrecoverctl and whose stalls from --test-only-stall-at-cycle.
  virtual bool stopSetpoints() noexcept = 0;
  virtual bool stallLoop(std::int64_t duration_ns) noexcept = 0;
};

class FaultInjector {
 public:
  /// `events` in time order (as the scenario loader leaves them); times count from release_ns.
  FaultInjector(std::vector<plant::FaultEvent> events, std::int64_t release_ns);

  /// Applies every event due by now_ns that has not been applied yet; returns how many. The
  /// register model must not be in a transfer meanwhile (qrecover-emu holds its lock). Events
  /// that need `hooks` when there are none, or that the hooks refuse, are skipped (counted).
  std::size_t apply(std::int64_t now_ns, EscBank& escs, Icm42688Model& imu,
                    plant::Quadrotor& vehicle, FaultHooks* hooks = nullptr) noexcept;

  /// Moves the release the script's times count from (none applied since is moved back).
  void setRelease(std::int64_t release_ns) noexcept { release_ns_ = release_ns; }

  [[nodiscard]] std::size_t applied() const noexcept { return next_; }
  [[nodiscard]] std::size_t total() const noexcept { return events_.size(); }
  /// Events this host could not play (see FaultHooks).
  [[nodiscard]] std::size_t skipped() const noexcept { return skipped_; }

 private:
  /// False when the event needed hooks that are missing or refused it.
  static bool inject(const plant::FaultEvent& event, std::int64_t now_ns, EscBank& escs,
                     Icm42688Model& imu, plant::Quadrotor& vehicle, FaultHooks* hooks) noexcept;

  std::vector<plant::FaultEvent> events_;
  std::int64_t release_ns_;
  std::size_t next_ = 0;
  std::size_t skipped_ = 0;
};

}  // namespace qrecover::emu
