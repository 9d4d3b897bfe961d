#include "tools/recorder/WriterTrust.hpp"

#include <utility>

namespace qrecover::recorder {

WriterTrust::WriterTrust(WriterTrustChecks checks) : checks_(std::move(checks)) {}

bool WriterTrust::onInfo(const ParticipantGuid& participant, const std::string& config_hash,
                         int pid) {
  if (isDaemon(participant)) {
    return true;
  }
  const std::string expected = checks_.expected_config_hash ? checks_.expected_config_hash() : "";
  const bool genuine = (expected.empty() || config_hash == expected) &&
                       (!checks_.alive || (pid > 0 && checks_.alive(pid)));
  if (daemon_ || !genuine) {
    refused_.insert(participant);
    return false;
  }
  daemon_ = participant;
  refused_.erase(participant);
  if (const auto early = dropped_from_.find(participant); early != dropped_from_.end()) {
    dropped_before_info_ += early->second;
    dropped_samples_ -= early->second;
    dropped_from_.erase(early);
  }
  return true;
}

void WriterTrust::daemonGone() {
  daemon_.reset();
}

bool WriterTrust::dropped(const ParticipantGuid& participant) {
  ++dropped_samples_;
  return ++dropped_from_[participant] == 1;
}

std::string toHex(const ParticipantGuid& guid) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text;
  for (const std::uint8_t byte : guid) {
    text += kHex[byte >> 4U];
    text += kHex[byte & 0xFU];
  }
  return text;
}

}  // namespace qrecover::recorder
