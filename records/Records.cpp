#include "records/Records.hpp"

namespace qrecover::daemon {

// Switches without a default, so that -Wswitch (in -Wall, an error here) names every
// enumerator added later and not given a string. The fallthrough return covers values
// outside the enumeration (a corrupt record), never a known one.

const char* toString(VehicleState state) noexcept {
  switch (state) {
    case VehicleState::kDisarmed:
      return "DISARMED";
    case VehicleState::kArmed:
      return "ARMED";
    case VehicleState::kFailsafe:
      return "FAILSAFE";
    case VehicleState::kKilled:
      return "KILLED";
  }
  return "?";
}

const char* toString(EventKind kind) noexcept {
  switch (kind) {
    case EventKind::kStateChanged:
      return "state_changed";
    case EventKind::kCommandAccepted:
      return "command_accepted";
    case EventKind::kCommandRefused:
      return "command_refused";
    case EventKind::kEscStale:
      return "esc_stale";
    case EventKind::kEscFresh:
      return "esc_fresh";
    case EventKind::kEscRebooted:
      return "esc_rebooted";
    case EventKind::kSetpointTimeout:
      return "setpoint_timeout";
    case EventKind::kForeignMaster:
      return "foreign_master";
    case EventKind::kEscErrors:
      return "esc_errors";
    case EventKind::kOverrun:
      return "overrun";
    case EventKind::kSetpointStreamStarted:
      return "setpoint_stream_started";
    case EventKind::kImuStatusChanged:
      return "imu_status_changed";
    case EventKind::kImuFault:
      return "imu_fault";
    case EventKind::kModeChanged:
      return "mode_changed";
    case EventKind::kCollision:
      return "collision";
    case EventKind::kCanLinkDown:
      return "can_link_down";
    case EventKind::kCanLinkUp:
      return "can_link_up";
    case EventKind::kCanErrorFrames:
      return "can_error_frames";
    case EventKind::kCanTxDropped:
      return "can_tx_dropped";
  }
  return "?";
}

const char* toString(Reason reason) noexcept {
  switch (reason) {
    case Reason::kNone:
      return "none";
    case Reason::kOperator:
      return "operator";
    case Reason::kEscStale:
      return "esc_stale";
    case Reason::kKilled:
      return "killed";
    case Reason::kAlreadyArmed:
      return "already_armed";
    case Reason::kNotArmed:
      return "not_armed";
    case Reason::kImuNotReady:
      return "imu_not_ready";
    case Reason::kConfigInvalid:
      return "config_invalid";
    case Reason::kForeignMaster:
      return "foreign_master";
    case Reason::kEscErrors:
      return "esc_errors";
    case Reason::kSetpointTimeout:
      return "setpoint_timeout";
    case Reason::kShutdown:
      return "shutdown";
    case Reason::kInvalidSetpoint:
      return "invalid_setpoint";
    case Reason::kImuLost:
      return "imu_lost";
    case Reason::kImuTransferError:
      return "imu_transfer_error";
    case Reason::kImuWrongWhoAmI:
      return "imu_wrong_who_am_i";
    case Reason::kImuConfigMismatch:
      return "imu_config_mismatch";
    case Reason::kImuFifoOverflow:
      return "imu_fifo_overflow";
    case Reason::kImuBadData:
      return "imu_bad_data";
    case Reason::kImuFrozen:
      return "imu_frozen";
    case Reason::kImuClipping:
      return "imu_clipping";
    case Reason::kImuReset:
      return "imu_reset";
    case Reason::kResumedInFlight:
      return "resumed_in_flight";
    case Reason::kCanLinkDown:
      return "can_link_down";
    case Reason::kCanBusErrors:
      return "can_bus_errors";
    case Reason::kCanBusOff:
      return "can_bus_off";
    case Reason::kCanQueueFull:
      return "can_queue_full";
    case Reason::kBusListening:
      return "bus_listening";
  }
  return "?";
}

const char* toString(ImuStatus status) noexcept {
  switch (status) {
    case ImuStatus::kStarting:
      return "starting";
    case ImuStatus::kCalibrating:
      return "calibrating";
    case ImuStatus::kReady:
      return "ready";
    case ImuStatus::kLost:
      return "lost";
  }
  return "?";
}

}  // namespace qrecover::daemon
