#include "daemon/command/PeerAccess.hpp"

#include <sys/socket.h>

#include <algorithm>
#include <cerrno>

namespace qrecover::daemon {
namespace {

// The peer's supplementary groups; ERANGE tells how much room they need (NGROUPS_MAX is
// 65536, so the loop ends).
std::optional<std::vector<gid_t>> peerGroups(int fd) {
  std::vector<gid_t> groups(32);
  for (;;) {
    auto length = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
    if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &length) == 0) {
      groups.resize(length / sizeof(gid_t));
      return groups;
    }
    if (errno != ERANGE || length <= groups.size() * sizeof(gid_t)) {
      return std::nullopt;
    }
    groups.resize(length / sizeof(gid_t));
  }
}

}  // namespace

std::optional<PeerCredentials> peerCredentials(int fd) {
  ucred cred{};
  socklen_t length = sizeof(cred);
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &length) != 0 || length != sizeof(cred)) {
    return std::nullopt;
  }
  std::optional<std::vector<gid_t>> groups = peerGroups(fd);
  if (!groups) {
    return std::nullopt;
  }
  return PeerCredentials{cred.pid, cred.uid, cred.gid, std::move(*groups)};
}

bool PeerAccess::allowed(const PeerCredentials& peer) const {
  if (peer.uid == 0 || peer.uid == own_uid_) {
    return true;
  }
  if (!group_) {
    return false;
  }
  return peer.gid == *group_ ||
         std::find(peer.groups.begin(), peer.groups.end(), *group_) != peer.groups.end();
}

}  // namespace qrecover::daemon
