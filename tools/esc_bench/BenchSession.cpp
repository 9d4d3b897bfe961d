#include "tools/esc_bench/BenchSession.hpp"

namespace qrecover::escbench {

const char* toString(BenchPhase phase) noexcept {
  switch (phase) {
    case BenchPhase::kListening:
      return "listening";
    case BenchPhase::kStarting:
      return "starting";
    case BenchPhase::kRunning:
      return "running";
    case BenchPhase::kStopping:
      return "stopping";
    case BenchPhase::kDisarming:
      return "disarming";
    case BenchPhase::kDone:
      return "done";
  }
  return "unknown";
}

BenchSession::BenchSession(can::EscLink& link, const BenchPlan& plan) noexcept
    : link_(link), plan_(plan) {}

void BenchSession::enter(BenchPhase phase, std::int64_t now_ns) noexcept {
  phase_ = phase;
  phase_start_ns_ = now_ns;
}

bool BenchSession::foreignMasterSeen() noexcept {
  // Our own frames never come back to us, so any RawCommand heard is someone else's.
  if (link_.counters().foreign_raw_commands == 0) {
    return false;
  }
  another_master_ = true;
  other_master_node_ = link_.lastForeignMasterNode();
  return true;
}

void BenchSession::keepArmed(std::int64_t now_ns) noexcept {
  if (now_ns >= next_arming_ns_) {
    link_.sendArmingStatus(true);
    next_arming_ns_ = now_ns + plan_.arming_period_ns;
  }
}

void BenchSession::sendZeros() noexcept {
  link_.sendRawCommand({0, 0, 0, 0});
}

void BenchSession::step(std::int64_t now_ns) noexcept {
  if (!started_) {
    started_ = true;
    enter(BenchPhase::kListening, now_ns);
  }
  link_.poll(now_ns);
  const std::int64_t in_phase_ns = now_ns - phase_start_ns_;
  const bool sending = phase_ == BenchPhase::kStarting || phase_ == BenchPhase::kRunning;
  if (sending && (stop_requested_ || foreignMasterSeen())) {
    // Two masters fighting over the motors is worse than stopped motors: stop either way.
    interrupted_ = stop_requested_;
    enter(BenchPhase::kStopping, now_ns);
  }
  switch (phase_) {
    case BenchPhase::kListening:
      if (foreignMasterSeen() || stop_requested_) {
        interrupted_ = stop_requested_;
        enter(BenchPhase::kDone, now_ns);  // nothing was sent: nothing to undo
      } else if (in_phase_ns >= plan_.listen_ns) {
        enter(BenchPhase::kStarting, now_ns);
        keepArmed(now_ns);
        sendZeros();
      }
      break;
    case BenchPhase::kStarting:
      keepArmed(now_ns);
      if (in_phase_ns >= plan_.zero_lead_ns) {
        enter(BenchPhase::kRunning, now_ns);
        if (link_.sendRawCommand(plan_.commands) == can::SendResult::kSent) {
          ++commands_sent_;
        }
      } else {
        sendZeros();
      }
      break;
    case BenchPhase::kRunning:
      if (in_phase_ns >= plan_.duration_ns) {
        enter(BenchPhase::kStopping, now_ns);
        sendZeros();
        break;
      }
      keepArmed(now_ns);
      if (link_.sendRawCommand(plan_.commands) == can::SendResult::kSent) {
        ++commands_sent_;
      }
      break;
    case BenchPhase::kStopping:
      sendZeros();
      if (now_ns - phase_start_ns_ >= plan_.zero_tail_ns) {
        enter(BenchPhase::kDisarming, now_ns);
      }
      break;
    case BenchPhase::kDisarming:
      link_.sendArmingStatus(false);
      if (++disarms_sent_ >= plan_.disarm_repeats) {
        enter(BenchPhase::kDone, now_ns);
      }
      break;
    case BenchPhase::kDone:
      break;
  }
}

}  // namespace qrecover::escbench
