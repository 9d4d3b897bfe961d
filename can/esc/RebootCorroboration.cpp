#include "can/esc/RebootCorroboration.hpp"

#include "can/dronecan/TransferId.hpp"

namespace qrecover::can {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

}  // namespace

RebootCorroboration::Boot RebootCorroboration::bootOf(std::uint32_t uptime_s,
                                                      std::int64_t time_ns) noexcept {
  const std::int64_t latest_ns = time_ns - std::int64_t{uptime_s} * kNsPerS;
  return Boot{.valid = true,
              .earliest_ns = latest_ns - kNsPerS,
              .latest_ns = latest_ns,
              .uptime_s = uptime_s,
              .seen_ns = time_ns};
}

bool RebootCorroboration::sameCount(const Boot& a, const Boot& b) noexcept {
  return a.earliest_ns - kSlackNs < b.latest_ns && b.earliest_ns - kSlackNs < a.latest_ns;
}

bool RebootCorroboration::restartFits(const Boot& boot, std::int64_t restart_ns) noexcept {
  return restart_ns > boot.earliest_ns - kSlackNs &&
         restart_ns <= boot.latest_ns + kFirstStatusWithinNs + kSlackNs;
}

bool RebootCorroboration::adopt(const Boot& boot) noexcept {
  const bool rebooted = boot.latest_ns > count_.latest_ns;  // a later boot: the uptime fell
  count_ = boot;
  candidate_.valid = false;
  restart_seen_ = false;  // one restart corroborates one reboot
  return rebooted;
}

bool RebootCorroboration::onNodeStatus(std::uint32_t uptime_s, std::int64_t time_ns) noexcept {
  const Boot boot = bootOf(uptime_s, time_ns);
  if (candidate_.valid && time_ns - candidate_.seen_ns > kCandidateLifetimeNs) {
    candidate_.valid = false;
  }
  if (!count_.valid) {
    count_ = boot;  // the first heartbeat sets the count: not having heard it before is no news
    return false;
  }
  if (sameCount(boot, count_)) {
    if (candidate_.valid && !sameCount(boot, candidate_)) {
      candidate_.valid = false;  // the ESC's own count goes on: the candidate was not its
    }
    count_ = boot;
    return false;
  }
  if (candidate_.valid && sameCount(boot, candidate_)) {
    // The claimed count again: it corroborates only by counting on, a while later.
    const bool counts_on =
        uptime_s > candidate_.uptime_s && time_ns - candidate_.seen_ns >= kMinCountingGapNs;
    return counts_on && adopt(boot);
  }
  candidate_ = boot;
  return restart_seen_ && restartFits(boot, restart_ns_) && adopt(boot);
}

bool RebootCorroboration::onEscStatus(std::uint8_t transfer_id, std::int64_t time_ns) noexcept {
  const bool restart =
      status_seen_ && transfer_id == 0 && last_transfer_id_ != dronecan::kTransferIdCount - 1U;
  status_seen_ = true;
  last_transfer_id_ = transfer_id;
  if (!restart) {
    return false;
  }
  restart_seen_ = true;
  restart_ns_ = time_ns;
  return candidate_.valid && restartFits(candidate_, time_ns) && adopt(candidate_);
}

}  // namespace qrecover::can
