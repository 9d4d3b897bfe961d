// Who may use the command socket: SO_PEERCRED and SO_PEERGROUPS on every connection, checked
// against root, the daemon's own user and the group (the process's gid or a supplementary
// group). Clients run in forked children that became `nobody`.
// These tests run as root here and in CI; they skip only where setuid is impossible.
#include <grp.h>
#include <sys/stat.h>
#include <unistd.h>

#include "tests/command/ServerFixture.hpp"

namespace qrecover::daemon::testing {
namespace {

class CommandAccess : public ServerFixture {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) {
      GTEST_SKIP() << "needs root to become another user";
    }
  }

  // Past the file mode, so that the connection reaches the SO_PEERCRED check.
  void openFileMode() { ASSERT_EQ(::chmod(socket.c_str(), 0666), 0); }

  static std::string groupNameOf(gid_t gid) {
    const group* entry = ::getgrgid(gid);
    return entry != nullptr ? entry->gr_name : "";
  }
};

TEST_F(CommandAccess, DeniesAUserOutsideTheGroup) {
  loop.start();
  startServer(commandConfig("root"));
  openFileMode();
  EXPECT_EQ(requestAs(socket, nobodyUid(), nobodyGid(), "arm\n"), "error permission denied\n");
  EXPECT_EQ(server->stats().denied, 1U);
  EXPECT_EQ(server->stats().connections, 0U);
  EXPECT_NE(warnings().find("denied pid"), std::string::npos) << warnings();
  // A barrier instead of a sleep: root's arm goes through the same ring after the denied one was
  // answered, so once root has its reply the loop has seen everything that came before it.
  EXPECT_EQ(requestLine(socket, "arm"), "ok armed");
  const std::vector<Command> received = loop.received();
  ASSERT_EQ(received.size(), 1U) << "a denied client's arm reached the loop";
  EXPECT_EQ(received[0].kind, CommandKind::kArm);
}

TEST_F(CommandAccess, TheFileModeKeepsOthersOutFirst) {
  loop.start();
  startServer(commandConfig("root"));
  EXPECT_EQ(requestAs(socket, nobodyUid(), nobodyGid(), "status\n"),
            "connect failed: errno " + std::to_string(EACCES));
}

TEST_F(CommandAccess, AllowsAGroupMemberByItsGid) {
  const std::string group = groupNameOf(nobodyGid());
  ASSERT_FALSE(group.empty()) << "nobody's group " << nobodyGid() << " has no name";
  loop.start();
  startServer(commandConfig(group));
  // No chmod: group read-write on the file is what lets it connect.
  const std::string reply = requestAs(socket, nobodyUid(), nobodyGid(), "arm\n");
  EXPECT_EQ(reply, "ok armed\n");
  EXPECT_EQ(server->stats().denied, 0U);
}

TEST_F(CommandAccess, AllowsAGroupMemberByASupplementaryGroup) {
  // As a login session, `sg`, or a DynamicUser's SupplementaryGroups= give it: neither the
  // process's gid nor the user database puts nobody in group root, only the process's groups.
  constexpr gid_t kUnrelatedGid = 4242;
  loop.start();
  startServer(commandConfig("root"));
  // No chmod: the group on the file is what lets it connect, as the kernel sees the groups.
  const std::string reply = requestAs(socket, nobodyUid(), kUnrelatedGid, "status\n", {0});
  EXPECT_EQ(reply.rfind("ok state=", 0), 0U) << reply;
  EXPECT_EQ(server->stats().denied, 0U);
}

TEST_F(CommandAccess, DeniesAProcessWithoutTheGroupWhateverTheUserDatabaseSays) {
  // The user database lists nobody in its own group, but this process holds other groups only:
  // access goes by the groups the kernel checks the socket file's mode with, not by a lookup.
  const std::string group = groupNameOf(nobodyGid());
  ASSERT_FALSE(group.empty());
  constexpr gid_t kUnrelatedGid = 4242;
  ASSERT_NE(kUnrelatedGid, nobodyGid());
  loop.start();
  startServer(commandConfig(group));
  openFileMode();
  EXPECT_EQ(requestAs(socket, nobodyUid(), kUnrelatedGid, "status\n", {4243}),
            "error permission denied\n");
  EXPECT_EQ(server->stats().denied, 1U);
}

TEST_F(CommandAccess, LetsOnlyRootInWhenTheGroupIsMissing) {
  loop.start();
  startServer(commandConfig("qrecover-test-no-such-group"));
  openFileMode();
  EXPECT_EQ(requestAs(socket, nobodyUid(), nobodyGid(), "status\n"), "error permission denied\n");
  EXPECT_EQ(requestLine(socket, "status").rfind("ok state=", 0), 0U);
}

}  // namespace
}  // namespace qrecover::daemon::testing
