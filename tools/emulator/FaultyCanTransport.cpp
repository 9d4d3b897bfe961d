#include "tools/emulator/FaultyCanTransport.hpp"

#include <cstddef>

namespace qrecover::emu {
namespace {

std::size_t indexOf(can::CanErrorClass c) {
  return static_cast<std::size_t>(c);
}

}  // namespace

void FaultyCanTransport::addErrorFrames(int count) noexcept {
  const auto frames = static_cast<std::uint64_t>(count);
  added_.error_frames_received += frames;
  added_.error_frames[indexOf(can::CanErrorClass::kProtocol)] += frames;
  added_.error_frames[indexOf(can::CanErrorClass::kBusError)] += frames;
}

void FaultyCanTransport::setLinkUp(bool up) noexcept {
  if (up == up_) {
    return;
  }
  up_ = up;
  ++(up ? added_.reopens : added_.link_losses);
}

can::SendResult FaultyCanTransport::send(const can::CanFrame& frame) noexcept {
  if (!up_) {
    ++added_.tx_dropped_link_down;
    return can::SendResult::kInterfaceDown;
  }
  if (now_ns_ < flood_until_ns_) {
    ++added_.tx_dropped_queue_full;
    return can::SendResult::kDroppedQueueFull;
  }
  return inner_.send(frame);
}

bool FaultyCanTransport::receive(can::CanFrame& frame) noexcept {
  if (!up_) {
    // A down interface delivers nothing: what the others sent meanwhile is lost to us.
    while (inner_.receive(frame)) {
    }
    return false;
  }
  return inner_.receive(frame);
}

const can::TransportCounters& FaultyCanTransport::counters() const noexcept {
  merged_ = inner_.counters();
  merged_.tx_dropped_queue_full += added_.tx_dropped_queue_full;
  merged_.tx_dropped_link_down += added_.tx_dropped_link_down;
  merged_.link_losses += added_.link_losses;
  merged_.reopens += added_.reopens;
  merged_.error_frames_received += added_.error_frames_received;
  for (std::size_t i = 0; i < merged_.error_frames.size(); ++i) {
    merged_.error_frames[i] += added_.error_frames[i];
  }
  return merged_;
}

}  // namespace qrecover::emu
