#pragma once
// Plays a scenario's [[faults.event]] script on the emulated parts: the ESCs (silent, errors,
// reboot) and the ICM-42688-P register model (WHO_AM_I, frozen data, bad FIFO headers, failed
// transfers, overflow), each at its time after the release. The same injector runs in qrecover-emu
// (real time, over vcan and spidev) and in the in-process simulation (tools/sim), so a fault
// scenario means the same thing on the bench and in the deterministic tests.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tools/emulator/EscBank.hpp"
#include "tools/emulator/imu/Icm42688Model.hpp"
#include "tools/plant/Scenario.hpp"

namespace qrecover::emu {

class FaultInjector {
 public:
  /// `events` in time order (as the scenario loader leaves them); times count from release_ns.
  FaultInjector(std::vector<plant::FaultEvent> events, std::int64_t release_ns);

  /// Applies every event due by now_ns that has not been applied yet; returns how many. The
  /// register model must not be in a transfer meanwhile (qrecover-emu holds its lock).
  std::size_t apply(std::int64_t now_ns, EscBank& escs, Icm42688Model& imu) noexcept;

  [[nodiscard]] std::size_t applied() const noexcept { return next_; }
  [[nodiscard]] std::size_t total() const noexcept { return events_.size(); }

 private:
  static void inject(const plant::FaultEvent& event, std::int64_t now_ns, EscBank& escs,
                     Icm42688Model& imu) noexcept;

  std::vector<plant::FaultEvent> events_;
  std::int64_t release_ns_;
  std::size_t next_ = 0;
};

}  // namespace qrecover::emu
