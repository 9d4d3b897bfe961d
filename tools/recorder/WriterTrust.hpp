#pragma once
// Which DDS participant the recorder takes for qrecoverd. Any local process may write
// rt/qrecover/* (without DDS Security nobody proves who wrote a sample), so only one participant
// at a time is the daemon: the first whose Info_ carries the expected configuration hash (any,
// when none is expected) and the pid of a live process, for as long as its Info_ writer stays
// matched. Samples of every other participant never reach the files: they are dropped and
// counted, and so can never make the total cap delete a recorded flight.
//
// Pure: the DDS side (qrecover_recorder_main.cpp) resolves each sample's writer to its
// participant's GUID and asks here.
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>

namespace qrecover::recorder {

using ParticipantGuid = std::array<std::uint8_t, 16>;

struct WriterTrustChecks {
  /// The configuration hash the daemon's Info_ must carry ("" = any); asked at every Info_.
  std::function<std::string()> expected_config_hash;
  /// Whether `pid` is a live process on this host.
  std::function<bool(int pid)> alive;
};

class WriterTrust {
 public:
  explicit WriterTrust(WriterTrustChecks checks);

  /// An Info_ from `participant`. True if that participant is the daemon now (taken just now,
  /// or already); false if it is refused (another daemon is matched, the hash differs, the pid is
  /// not alive).
  bool onInfo(const ParticipantGuid& participant, const std::string& config_hash, int pid);
  /// The daemon's Info_ writer is not matched any more: the next Info_ may be the daemon.
  void daemonGone();

  [[nodiscard]] bool isDaemon(const ParticipantGuid& participant) const noexcept {
    return daemon_ && *daemon_ == participant;
  }
  [[nodiscard]] bool hasDaemon() const noexcept { return daemon_.has_value(); }
  /// Whether `participant` sent an Info_ that was refused (its samples will never be taken).
  [[nodiscard]] bool refused(const ParticipantGuid& participant) const {
    return refused_.count(participant) > 0;
  }

  /// Counts one sample dropped from `participant`; true the first time for it (say so once).
  bool dropped(const ParticipantGuid& participant);
  /// Samples and writers dropped that never became the daemon: the other writers.
  [[nodiscard]] std::uint64_t droppedSamples() const noexcept { return dropped_samples_; }
  [[nodiscard]] std::size_t droppedWriters() const noexcept { return dropped_from_.size(); }
  /// Samples the daemon sent before its Info_ reached the recorder (the topics' order is not
  /// guaranteed under load): lost from its recording, but no other writer's.
  [[nodiscard]] std::uint64_t droppedBeforeInfo() const noexcept { return dropped_before_info_; }

 private:
  WriterTrustChecks checks_;
  std::optional<ParticipantGuid> daemon_;
  std::set<ParticipantGuid> refused_;
  std::map<ParticipantGuid, std::uint64_t> dropped_from_;  // samples per writer
  std::uint64_t dropped_samples_ = 0;
  std::uint64_t dropped_before_info_ = 0;
};

/// "0123...ef" of a participant's GUID, for the log.
std::string toHex(const ParticipantGuid& guid);

}  // namespace qrecover::recorder
