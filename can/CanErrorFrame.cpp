#include "can/CanErrorFrame.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

#include <cstddef>

namespace qrecover::can {
namespace {

// Both enums list the kernel's bits from the lowest up, so that bit = 1 << index;
// these asserts tie that order to linux/can/error.h.
constexpr std::uint32_t bitOf(CanErrorClass c) {
  return 1U << static_cast<unsigned>(c);
}
static_assert(bitOf(CanErrorClass::kTxTimeout) == CAN_ERR_TX_TIMEOUT);
static_assert(bitOf(CanErrorClass::kLostArbitration) == CAN_ERR_LOSTARB);
static_assert(bitOf(CanErrorClass::kController) == CAN_ERR_CRTL);
static_assert(bitOf(CanErrorClass::kProtocol) == CAN_ERR_PROT);
static_assert(bitOf(CanErrorClass::kTransceiver) == CAN_ERR_TRX);
static_assert(bitOf(CanErrorClass::kNoAck) == CAN_ERR_ACK);
static_assert(bitOf(CanErrorClass::kBusOff) == CAN_ERR_BUSOFF);
static_assert(bitOf(CanErrorClass::kBusError) == CAN_ERR_BUSERROR);
static_assert(bitOf(CanErrorClass::kRestarted) == CAN_ERR_RESTARTED);

constexpr unsigned bitOf(CanControllerProblem p) {
  return 1U << static_cast<unsigned>(p);
}
static_assert(bitOf(CanControllerProblem::kRxOverflow) == CAN_ERR_CRTL_RX_OVERFLOW);
static_assert(bitOf(CanControllerProblem::kTxOverflow) == CAN_ERR_CRTL_TX_OVERFLOW);
static_assert(bitOf(CanControllerProblem::kRxWarning) == CAN_ERR_CRTL_RX_WARNING);
static_assert(bitOf(CanControllerProblem::kTxWarning) == CAN_ERR_CRTL_TX_WARNING);
static_assert(bitOf(CanControllerProblem::kRxPassive) == CAN_ERR_CRTL_RX_PASSIVE);
static_assert(bitOf(CanControllerProblem::kTxPassive) == CAN_ERR_CRTL_TX_PASSIVE);
static_assert(bitOf(CanControllerProblem::kActive) == CAN_ERR_CRTL_ACTIVE);

constexpr auto kClassCount = static_cast<std::size_t>(CanErrorClass::kCount);
constexpr auto kProblemCount = static_cast<std::size_t>(CanControllerProblem::kCount);

}  // namespace

std::uint32_t errorClassBit(CanErrorClass error_class) noexcept {
  return bitOf(error_class);
}

std::uint8_t controllerProblemBit(CanControllerProblem problem) noexcept {
  return static_cast<std::uint8_t>(bitOf(problem));
}

bool CanErrorFrame::has(CanErrorClass error_class) const noexcept {
  return (classes & bitOf(error_class)) != 0;
}

bool CanErrorFrame::has(CanControllerProblem problem) const noexcept {
  return has(CanErrorClass::kController) && (controller & bitOf(problem)) != 0;
}

CanErrorFrame parseErrorFrame(
    std::uint32_t can_id, const std::array<std::uint8_t, CanFrame::kMaxDataLength>& data) noexcept {
  CanErrorFrame frame;
  frame.classes = can_id & CAN_ERR_MASK;
  // A byte belongs to its class only: drivers leave the others zero, but a
  // frame injected by hand need not.
  if (frame.has(CanErrorClass::kController)) {
    frame.controller = data[1];
  }
  if (frame.has(CanErrorClass::kProtocol)) {
    frame.protocol_type = data[2];
    frame.protocol_location = data[3];
  }
  if (frame.has(CanErrorClass::kTransceiver)) {
    frame.transceiver = data[4];
  }
  frame.tx_error_counter = data[6];
  frame.rx_error_counter = data[7];
  return frame;
}

void countErrorFrame(const CanErrorFrame& frame, TransportCounters& counters) noexcept {
  ++counters.error_frames_received;
  for (std::size_t i = 0; i < kClassCount; ++i) {
    if (frame.has(static_cast<CanErrorClass>(i))) {
      ++counters.error_frames[i];
    }
  }
  for (std::size_t i = 0; i < kProblemCount; ++i) {
    if (frame.has(static_cast<CanControllerProblem>(i))) {
      ++counters.controller_problems[i];
    }
  }
}

CanBusState nextBusState(CanBusState current, const CanErrorFrame& frame) noexcept {
  using P = CanControllerProblem;
  if (frame.has(CanErrorClass::kBusOff)) {
    return CanBusState::kBusOff;
  }
  if (frame.has(CanErrorClass::kRestarted)) {
    return CanBusState::kErrorActive;
  }
  if (frame.has(P::kRxPassive) || frame.has(P::kTxPassive)) {
    return CanBusState::kErrorPassive;
  }
  if (frame.has(P::kRxWarning) || frame.has(P::kTxWarning)) {
    return CanBusState::kErrorWarning;
  }
  if (frame.has(P::kActive)) {
    return CanBusState::kErrorActive;
  }
  return current;
}

}  // namespace qrecover::can
