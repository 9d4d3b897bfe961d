// The reply half of the protocol (CommandProtocol.hpp): formatting on the daemon's side,
// classification on the client's.
#include <array>
#include <charconv>
#include <string>
#include <type_traits>

#include "daemon/command/CommandProtocol.hpp"

namespace qrecover::daemon {
namespace {

// "motor 3 reports" / "motors 1, 3 report": from the event, else from the cycle's mask.
std::string staleMotors(std::uint8_t motor, std::uint8_t mask) {
  std::string list;
  int count = 0;
  const unsigned event_motor = motor;
  const unsigned stale_mask = mask;
  for (unsigned i = 0; i < 4; ++i) {
    const bool stale = event_motor != 0 ? event_motor == i + 1 : ((stale_mask >> i) & 1U) != 0;
    if (stale) {
      list += (count++ == 0 ? "" : ", ") + std::to_string(i + 1);
    }
  }
  if (count == 0) {
    return "an ESC reports no status";
  }
  return (count == 1 ? "motor " : "motors ") + list + (count == 1 ? " reports" : " report") +
         " no status";
}

std::string explanation(const EventRecord& reply, std::uint8_t esc_stale_mask) {
  switch (reply.reason) {
    case Reason::kEscStale:
      return staleMotors(reply.motor, esc_stale_mask);
    case Reason::kKilled:
      return "kill is latched: disarm first";
    case Reason::kAlreadyArmed:
      return "already armed";
    case Reason::kNotArmed:
      return "not armed";
    case Reason::kImuNotReady:
      return "the IMU is not ready (starting, or measuring the gyro bias at rest)";
    case Reason::kImuLost:
      return "the IMU stopped delivering samples";
    case Reason::kImuTransferError:
    case Reason::kImuWrongWhoAmI:
    case Reason::kImuConfigMismatch:
    case Reason::kImuFifoOverflow:
    case Reason::kImuBadData:
    case Reason::kImuFrozen:
    case Reason::kImuClipping:
    case Reason::kImuReset:
      return std::string("IMU fault ") + toString(reply.reason);
    case Reason::kConfigInvalid:
      return "the configuration is invalid";
    case Reason::kForeignMaster:
      return "another node sends RawCommand or ArmingStatus on the bus";
    case Reason::kBusListening:
      return "listening to the ESC bus for another master first";
    case Reason::kEscErrors:
      return "ESC " + std::to_string(reply.motor) + " reported errors in the last second";
    case Reason::kSetpointTimeout:
      return "the setpoint stream is not running";
    case Reason::kShutdown:
      return "qrecoverd is shutting down";
    case Reason::kOperator:
      return "by operator request";
    case Reason::kInvalidSetpoint:
      return "not finite, not a unit quaternion or thrust outside [0, 1]";
    case Reason::kResumedInFlight:
      return "resumed in flight after a restart";
    case Reason::kCanLinkDown:
      return "the CAN interface is down";
    case Reason::kCanBusErrors:
    case Reason::kCanBusOff:
    case Reason::kCanQueueFull:
      return std::string("CAN fault ") + toString(reply.reason);
    case Reason::kNone:
      return "no reason given";
  }
  return "reason " + std::to_string(static_cast<unsigned>(reply.reason));
}

std::string_view doneText(RequestKind kind) {
  switch (kind) {
    case RequestKind::kArm:
      return "ok armed";
    case RequestKind::kDisarm:
      return "ok disarmed";
    case RequestKind::kKill:
      return "ok killed";
    case RequestKind::kStatus:
    case RequestKind::kSetpoint:
      break;
  }
  return "ok";
}

std::string shortest(float value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

template <class T>
std::string joined(const std::array<T, 4>& values) {
  std::string text;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i != 0) {
      text += ',';
    }
    if constexpr (std::is_floating_point_v<T>) {
      text += shortest(values[i]);
    } else {
      text += std::to_string(values[i]);
    }
  }
  return text;
}

}  // namespace

std::string formatCommandReply(RequestKind kind, const EventRecord& reply,
                               std::uint8_t esc_stale_mask) {
  if (reply.kind == EventKind::kCommandAccepted) {
    return std::string(doneText(kind));
  }
  if (reply.kind == EventKind::kCommandRefused) {
    return "refused " + std::string(reasonToken(reply.reason)) + ": " +
           explanation(reply, esc_stale_mask);
  }
  return "error the loop answered with an unexpected event";
}

std::string formatStatus(const StatusView& status) {
  const CycleRecord& c = status.cycle;
  const bool armed = c.state == VehicleState::kArmed || c.state == VehicleState::kFailsafe;
  constexpr std::string_view kHex = "0123456789abcdef";
  std::string line = "ok state=" + std::string(stateToken(c.state));
  line += std::string(" armed=") + (armed ? "yes" : "no");
  line += " cycle=" + std::to_string(c.cycle);
  line += " age_ms=" + std::to_string(status.age_ms);
  line += std::string(" esc_stale_mask=0x") + kHex[c.esc_stale_mask >> 4U] +
          kHex[c.esc_stale_mask & 0xFU];
  line += " rpm=" + joined(c.esc_rpm);
  line += " command=" + joined(c.command);
  line += std::string(" setpoint=") + (c.setpoint_from_stream ? "active" : "none");
  line += " attitude=" + joined(c.setpoint_attitude_wxyz);
  line += " thrust=" + shortest(c.setpoint_collective_thrust);
  line += " setpoint_age_ms=" +
          (status.setpoint_age_ms < 0 ? std::string("-") : std::to_string(status.setpoint_age_ms));
  line += " late=" + std::to_string(c.late_wakeups);
  line += " missed=" + std::to_string(c.missed_periods);
  line += " can_tx_dropped=" + std::to_string(c.can_tx_dropped);
  line += " imu=" + std::string(toString(c.imu_status));
  line += " imu_samples=" + std::to_string(c.imu_samples_total);
  line += " imu_overflows=" + std::to_string(c.imu_fifo_overflows);
  line += " imu_errors=" + std::to_string(c.imu_errors);
  line += " estimate=" + joined(c.attitude_wxyz);
  line += std::string(" telemetry=") + status.telemetry;
  return line;
}

Reply classifyReply(std::string_view line) noexcept {
  struct Word {
    std::string_view word;
    ReplyStatus status;
  };
  static constexpr std::array<Word, 3> kWords{{{"ok", ReplyStatus::kOk},
                                               {"refused", ReplyStatus::kRefused},
                                               {"error", ReplyStatus::kError}}};
  for (const Word& w : kWords) {
    if (line == w.word) {
      return Reply{w.status, {}};
    }
    if (line.size() > w.word.size() && line.starts_with(w.word) && line[w.word.size()] == ' ') {
      return Reply{w.status, line.substr(w.word.size() + 1)};
    }
  }
  return Reply{ReplyStatus::kMalformed, line};
}

}  // namespace qrecover::daemon
