#include "tools/emulator/FaultInjector.hpp"

#include <cmath>
#include <utility>

namespace qrecover::emu {

FaultInjector::FaultInjector(std::vector<plant::FaultEvent> events, std::int64_t release_ns)
    : events_(std::move(events)), release_ns_(release_ns) {}

std::size_t FaultInjector::apply(std::int64_t now_ns, EscBank& escs, Icm42688Model& imu) noexcept {
  const std::size_t before = next_;
  while (next_ < events_.size() &&
         release_ns_ + std::llround(events_[next_].at_s * 1e9) <= now_ns) {
    inject(events_[next_], now_ns, escs, imu);
    ++next_;
  }
  return next_ - before;
}

void FaultInjector::inject(const plant::FaultEvent& event, std::int64_t now_ns, EscBank& escs,
                           Icm42688Model& imu) noexcept {
  EmulatedEsc& esc = escs.esc(static_cast<std::size_t>(event.motor - 1));
  switch (event.kind) {
    case plant::FaultKind::kEscSilent:
      esc.setSilent(true);
      break;
    case plant::FaultKind::kEscResume:
      esc.setSilent(false);
      break;
    case plant::FaultKind::kEscErrors:
      esc.addErrors(static_cast<std::uint32_t>(event.count));
      break;
    case plant::FaultKind::kEscReboot:
      esc.reboot(now_ns);
      break;
    case plant::FaultKind::kImuWhoAmI:
      imu.setWhoAmI(static_cast<std::uint8_t>(event.value));
      break;
    case plant::FaultKind::kImuFrozen:
      imu.setFrozen(true);
      break;
    case plant::FaultKind::kImuUnfrozen:
      imu.setFrozen(false);
      break;
    case plant::FaultKind::kImuBadHeaders:
      imu.corruptNextHeaders(event.count);
      break;
    case plant::FaultKind::kImuTransferErrors:
      imu.failNextTransfers(event.count);
      break;
    case plant::FaultKind::kImuOverflow:
      imu.forceOverflow();
      break;
  }
}

}  // namespace qrecover::emu
