#pragma once
// Who may use the command socket, checked on every connection from the peer's SO_PEERCRED and
// SO_PEERGROUPS (Linux >= 4.13): the credentials the process had when it connected, as the
// kernel holds them. The file mode already keeps others out; this is the second lock, and the
// one that still holds if the file's mode or group is changed by hand. Both go by the
// process's own groups (a login's, `sg`'s, a unit's SupplementaryGroups= or a DynamicUser's),
// never by the user database, which may disagree with the process and may block on a network
// directory.
#include <sys/types.h>

#include <optional>
#include <vector>

namespace qrecover::daemon {

struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::vector<gid_t> groups;  ///< supplementary
};

/// The credentials of the process at the other end of a connected Unix socket; empty if the
/// kernel gives either its SO_PEERCRED or its SO_PEERGROUPS.
std::optional<PeerCredentials> peerCredentials(int fd);

class PeerAccess {
 public:
  /// `group`: the command group's id, or empty when it does not exist (then only root and
  /// `own_uid` are let in).
  PeerAccess(std::optional<gid_t> group, uid_t own_uid) : group_(group), own_uid_(own_uid) {}

  /// Root, the daemon's own user, and members of the group: the peer's gid or one of its
  /// supplementary groups.
  bool allowed(const PeerCredentials& peer) const;

 private:
  std::optional<gid_t> group_;
  uid_t own_uid_;
};

}  // namespace qrecover::daemon
