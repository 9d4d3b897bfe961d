#pragma once
// One DroneCAN ESC node as AM32 firmware behaves (reference sheet §3; AM32
// Src/DroneCAN/DroneCAN.c), for the emulator qrecover-emu and for deterministic tests: what it
// accepts from the bus, what its output command and motor speed do, and the telemetry it sends.
// Pure: frames come from and go to a CanTransport, time is passed in [ns]; no allocation, no system
// calls, no clock reads.
//
// Spinning needs, as on AM32: the latest ArmingStatus (from any node) at 255, then a zero
// command in our esc_index slot, then a positive command. Where AM32 is more lenient this model
// is stricter, so that a master that works against it works against the real ESC:
//  - AM32 keeps its zero-throttle arming across a DroneCAN disarm; here a new ArmingStatus 255
//    needs a new zero command.
//  - After 250 ms without RawCommand AM32 zeroes its input but stays armed, so the next positive
//    command spins it at once (only after 0.5 s without any transfer does it reset itself and
//    need zero again). Here the timeout also needs a zero command again, by default
//    (require_zero_after_timeout; false gives AM32's resume).
// Negative commands (reverse, bidirectional ESCs only) are zero throttle, as AM32's
// handle_RawCommand maps them when not bidirectional: the motor never reverses.
#include <cstddef>
#include <cstdint>

#include "can/CanTransport.hpp"
#include "can/dronecan/NodeStatus.hpp"
#include "can/dronecan/Reassembler.hpp"
#include "can/dronecan/TransferId.hpp"

namespace qrecover::emu {

struct EmulatedEscConfig {
  std::uint8_t node_id = 20;   ///< [1, 125]
  std::uint8_t esc_index = 0;  ///< our slot in RawCommand::cmd [0, 19]
  /// Priority of esc.Status and NodeStatus: AM32 sends both at CANARD_TRANSFER_PRIORITY_LOW.
  std::uint8_t priority = 24;
  /// Motor speed at command 8191 [rev/min]. A placeholder for a 5-inch motor on 4S (about
  /// 2000 kV x 16 V, loaded); the plant model will replace this linear map.
  double full_scale_rpm = 30'000.0;
  /// First-order lag of the speed behind its target [s] (5-inch class: about 20 ms).
  double time_constant_s = 0.020;
  /// Output forced to zero after this long without a RawCommand for our slot [ns] (AM32: 250 ms).
  std::int64_t command_timeout_ns = 250'000'000;
  /// After the timeout, a zero command is needed again before spinning (see the header comment).
  bool require_zero_after_timeout = true;
  std::int64_t status_period_ns = 40'000'000;          ///< esc.Status at 25 Hz (AM32 TELEM_RATE)
  std::int64_t node_status_period_ns = 1'000'000'000;  ///< NodeStatus at 1 Hz
  float supply_voltage_v = 16.0F;                      ///< reported voltage: a charged 4S pack [V]
  /// Current at full speed [A]; a propeller's power grows with speed cubed, so the current does
  /// too (at a constant voltage).
  float full_speed_current_a = 30.0F;
  float idle_current_a = 0.1F;            ///< the ESC's own draw [A]
  float ambient_temperature_k = 298.15F;  ///< [K]
  /// Steady-state temperature rise per ampere [K/A]; no thermal lag is modelled.
  float temperature_rise_k_per_a = 1.0F;
  /// At most this many frames are taken per step() [frames].
  std::size_t max_frames_per_step = 256;
};

/// Why the output command changed.
enum class OutputReason : std::uint8_t {
  kCommand,   ///< a RawCommand set it
  kDisarmed,  ///< an ArmingStatus other than 255 stopped the motor
  kTimeout,   ///< no RawCommand for command_timeout_ns
  kReboot,    ///< the ESC restarted (a fault)
};

[[nodiscard]] const char* toString(OutputReason reason) noexcept;

class EmulatedEsc;

/// Told of every change of an ESC's output command (the emulator's trace file, tests).
class OutputObserver {
 public:
  virtual ~OutputObserver() = default;
  virtual void onOutputChange(const EmulatedEsc& esc, std::int64_t time_ns, std::int16_t output,
                              OutputReason reason) noexcept = 0;

 protected:
  OutputObserver() = default;
  OutputObserver(const OutputObserver&) = default;
  OutputObserver& operator=(const OutputObserver&) = default;
};

struct EmulatedEscCounters {
  std::uint64_t frames_received = 0;
  std::uint64_t raw_commands = 0;           ///< RawCommand transfers, for us or not
  std::uint64_t commands_for_us = 0;        ///< ... holding our slot (these refresh the timeout)
  std::uint64_t commands_without_slot = 0;  ///< ... too short to hold our slot: ignored
  std::uint64_t negative_commands = 0;      ///< taken as zero throttle
  std::uint64_t rejected_disarmed = 0;      ///< positive while ArmingStatus is not 255
  std::uint64_t rejected_before_zero = 0;   ///< positive before the zero command
  std::uint64_t arming_status = 0;          ///< ArmingStatus transfers
  std::uint64_t timeouts = 0;               ///< command_timeout_ns elapsed without RawCommand
  std::uint64_t reboots = 0;
  std::uint64_t status_sent = 0;
  std::uint64_t node_status_sent = 0;
  std::uint64_t send_failures = 0;  ///< transfers the transport did not take
  std::uint64_t silenced = 0;       ///< transfers not sent because of the silent fault
};

class EmulatedEsc {
 public:
  EmulatedEsc(can::CanTransport& transport, const EmulatedEscConfig& config) noexcept;

  /// Takes the frames waiting in the transport, then advance(now_ns): for an ESC with a
  /// transport of its own.
  void step(std::int64_t now_ns) noexcept;
  /// One received frame, for ESCs sharing a transport (EscBank); its timestamp_ns is its
  /// receive time on the clock of advance().
  void accept(const can::CanFrame& frame) noexcept;
  /// The command timeout, the speed, and the telemetry due by now_ns.
  void advance(std::int64_t now_ns) noexcept;

  void setObserver(OutputObserver* observer) noexcept { observer_ = observer; }

  // Faults, for tests and scenarios.
  /// Stops (or resumes) transmitting: no esc.Status, no NodeStatus; still obeys commands.
  void setSilent(bool silent) noexcept { silent_ = silent; }
  /// Adds to the error count it reports.
  void addErrors(std::uint32_t count) noexcept { error_count_ += count; }
  /// The health its NodeStatus reports.
  void setHealth(dronecan::NodeStatus::Health health) noexcept { health_ = health; }
  /// Restarts: uptime from 0, output zero, arming and the zero command forgotten, error count
  /// and transfer ids reset; the rotor coasts down.
  void reboot(std::int64_t now_ns) noexcept;

  /// The plant's motor behind this ESC (qrecover-emu's physics): from the first call on, the
  /// esc.Status it sends reports this speed, battery voltage and current instead of the ESC's own
  /// first-order speed model. Called every step, before advance().
  void setRotorTelemetry(double speed_rpm, float voltage_v, float current_a) noexcept;

  [[nodiscard]] std::int16_t outputCommand() const noexcept { return output_; }
  [[nodiscard]] double speedRpm() const noexcept { return speed_rpm_; }
  /// The latest ArmingStatus said 255.
  [[nodiscard]] bool armed() const noexcept { return armed_; }
  /// Armed and the zero command seen since: a positive command spins the motor.
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  [[nodiscard]] std::uint32_t uptimeS(std::int64_t now_ns) const noexcept;
  [[nodiscard]] std::uint32_t errorCount() const noexcept { return error_count_; }
  [[nodiscard]] const EmulatedEscCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const dronecan::RxStats& rxStats() const noexcept { return rx_.stats(); }
  [[nodiscard]] const EmulatedEscConfig& config() const noexcept { return config_; }

 private:
  void onRawCommand(std::int16_t command, std::int64_t time_ns) noexcept;
  void onArmingStatus(std::uint8_t status, std::int64_t time_ns) noexcept;
  void setOutput(std::int16_t output, OutputReason reason, std::int64_t time_ns) noexcept;
  void updateSpeed(std::int64_t now_ns) noexcept;
  void sendTelemetry(std::int64_t now_ns) noexcept;
  template <typename T>
  void publish(const T& message, std::uint64_t& sent) noexcept;
  void start(std::int64_t now_ns) noexcept;

  can::CanTransport& transport_;
  EmulatedEscConfig config_;
  dronecan::Reassembler rx_;
  dronecan::TransferIdCounters transfer_ids_;
  OutputObserver* observer_ = nullptr;

  bool started_ = false;
  std::int64_t boot_ns_ = 0;
  std::int64_t speed_time_ns_ = 0;  // the speed is integrated up to here
  std::int64_t next_status_ns_ = 0;
  std::int64_t next_node_status_ns_ = 0;

  bool armed_ = false;
  bool enabled_ = false;
  bool have_command_ = false;  // a command for us arrived and has not timed out
  std::int64_t last_command_ns_ = 0;
  std::int16_t output_ = 0;
  double speed_rpm_ = 0.0;
  bool plant_attached_ = false;  // setRotorTelemetry() drives speed, voltage and current
  float voltage_v_ = 0.0F;
  float current_a_ = 0.0F;

  bool silent_ = false;
  std::uint32_t error_count_ = 0;
  dronecan::NodeStatus::Health health_ = dronecan::NodeStatus::Health::kOk;
  std::uint16_t commands_since_node_status_ = 0;
  EmulatedEscCounters counters_{};
};

}  // namespace qrecover::emu
