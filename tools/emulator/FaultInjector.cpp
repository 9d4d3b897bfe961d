#include "tools/emulator/FaultInjector.hpp"

#include <cmath>
#include <utility>

namespace qrecover::emu {
namespace {

constexpr std::int64_t kNsPerMs = 1'000'000;

}  // namespace

FaultInjector::FaultInjector(std::vector<plant::FaultEvent> events, std::int64_t release_ns)
    : events_(std::move(events)), release_ns_(release_ns) {}

std::size_t FaultInjector::apply(std::int64_t now_ns, EscBank& escs, Icm42688Model& imu,
                                 plant::Quadrotor& vehicle, FaultHooks* hooks) noexcept {
  const std::size_t before = next_;
  while (next_ < events_.size() &&
         release_ns_ + std::llround(events_[next_].at_s * 1e9) <= now_ns) {
    if (!inject(events_[next_], now_ns, escs, imu, vehicle, hooks)) {
      ++skipped_;
    }
    ++next_;
  }
  return next_ - before;
}

bool FaultInjector::inject(const plant::FaultEvent& event, std::int64_t now_ns, EscBank& escs,
                           Icm42688Model& imu, plant::Quadrotor& vehicle,
                           FaultHooks* hooks) noexcept {
  EmulatedEsc& esc = escs.esc(static_cast<std::size_t>(event.motor - 1));
  const std::int64_t duration_ns = std::int64_t{event.count} * kNsPerMs;
  switch (event.kind) {
    case plant::FaultKind::kEscSilent:
      esc.setSilent(true);
      return true;
    case plant::FaultKind::kEscResume:
      esc.setSilent(false);
      return true;
    case plant::FaultKind::kEscErrors:
      esc.addErrors(static_cast<std::uint32_t>(event.count));
      return true;
    case plant::FaultKind::kEscReboot:
      esc.reboot(now_ns);
      return true;
    case plant::FaultKind::kImuWhoAmI:
      imu.setWhoAmI(static_cast<std::uint8_t>(event.value));
      return true;
    case plant::FaultKind::kImuFrozen:
      imu.setFrozen(true);
      return true;
    case plant::FaultKind::kImuUnfrozen:
      imu.setFrozen(false);
      return true;
    case plant::FaultKind::kImuBadHeaders:
      imu.corruptNextHeaders(event.count);
      return true;
    case plant::FaultKind::kImuTransferErrors:
      imu.failNextTransfers(event.count);
      return true;
    case plant::FaultKind::kImuOverflow:
      imu.forceOverflow();
      return true;
    case plant::FaultKind::kImuClipping:
      imu.clipNextSamples(event.count);
      return true;
    case plant::FaultKind::kImuInvalidSamples:
      imu.invalidateNextSamples(event.count);
      return true;
    case plant::FaultKind::kCanErrorFrames:
      return hooks != nullptr && hooks->canErrorFrames(event.count);
    case plant::FaultKind::kCanLinkDown:
      return hooks != nullptr && hooks->canLink(false);
    case plant::FaultKind::kCanLinkUp:
      return hooks != nullptr && hooks->canLink(true);
    case plant::FaultKind::kCanFlood:
      return hooks != nullptr && hooks->canFlood(duration_ns);
    case plant::FaultKind::kSetpointStop:
      return hooks != nullptr && hooks->stopSetpoints();
    case plant::FaultKind::kLoopStall:
      return hooks != nullptr && hooks->stallLoop(duration_ns);
    case plant::FaultKind::kMotorThrust:
      vehicle.setMotorThrustScale(event.motor - 1, event.scale);
      return true;
  }
  return false;
}

}  // namespace qrecover::emu
