// Kill always gets through: idle clients cannot take every slot, and a client that pipelines
// requests cannot make another client's kill wait. The fake loop takes the ring once per cycle,
// at most LoopCore::kMaxCommandsPerCycle commands, as the real one does, so that the assertions
// count loop cycles between the kill's arrival and the KILLED transition, not wall-clock time.
#include <memory>

#include "tests/command/ServerFixture.hpp"

namespace qrecover::daemon::testing {
namespace {

using std::chrono::milliseconds;

// Long beside the server's own work on a request (microseconds), so that a cycle count
// measures queueing, not how fast this host schedules the server's thread.
constexpr milliseconds kLoopPeriod{10};

class KillPriority : public ServerFixture {
 protected:
  // Connected and accepted: the server has counted each one.
  void connectIdleClients(std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
      idle_.push_back(std::make_unique<RawClient>(socket));
    }
    ASSERT_TRUE(waitUntil([&] { return server->stats().connections >= count; }, milliseconds(3000)))
        << server->stats().connections << " of " << count << " idle clients accepted";
  }

  // With a client pipelining `arm` as fast as it can, another client's kill: the loop cycles
  // from its arrival to the cycle that carried it out.
  void expectKillWithinTwoCyclesBesideAPipeliner() {
    Pipeliner pipeliner(socket);
    ASSERT_TRUE(waitUntil([&] { return pipeliner.replies() >= 5; }, milliseconds(3000)))
        << "the pipelining client got " << pipeliner.replies() << " replies, the first '"
        << pipeliner.firstReply() << "'";
    RawClient killer(socket);
    const std::uint64_t arrived = loop.cycles();
    killer.send("kill\n");
    const std::optional<std::string> reply = killer.readLine(milliseconds(3000));
    // The fake loop answers the kill (through the board) before it notes the cycle it handled it
    // in: the reply may come first, so wait for the note; its cycle is the one of the handling.
    (void)waitUntil([&] { return loop.killedInCycle().has_value(); }, milliseconds(1000));
    const std::optional<std::uint64_t> killed = loop.killedInCycle();
    EXPECT_EQ(reply, "ok killed");
    ASSERT_TRUE(killed.has_value())
        << "no KILLED after " << loop.cycles() - arrived << " loop cycles";
    EXPECT_LE(*killed - arrived, 2U)
        << "kill arrived after cycle " << arrived << ", carried out in cycle " << *killed;
  }

  std::vector<std::unique_ptr<RawClient>> idle_;
};

TEST_F(KillPriority, SixteenIdleClientsDoNotLockOutKill) {
  loop.start();
  startServer();
  connectIdleClients(16);
  EXPECT_EQ(requestLine(socket, "kill"), "ok killed");
}

TEST_F(KillPriority, KillOvertakesAClientPipeliningArm) {
  loop.startPeriodic(kLoopPeriod);
  startServer();
  expectKillWithinTwoCyclesBesideAPipeliner();
}

TEST_F(KillPriority, KillIsCarriedOutWithinTwoCyclesBesideIdleAndPipeliningClients) {
  loop.startPeriodic(kLoopPeriod);
  startServer();
  connectIdleClients(16);
  expectKillWithinTwoCyclesBesideAPipeliner();
}

TEST_F(KillPriority, AnotherClientIsServedWhileARequestWaitsForTheLoop) {
  loop.setAnswering(false);
  loop.start();
  startServer(commandConfig(),
              CommandServerOptions{.reply_timeout = milliseconds(3000), .warn = {}});
  RawClient waiting(socket);
  waiting.send("arm\narm\n");
  ASSERT_TRUE(loop.waitForCommands(1, milliseconds(2000)));
  // Far inside the 3 s the first client's arm may wait: a reply now was not queued behind it.
  RawClient other(socket);
  other.send("status\n");
  EXPECT_EQ(other.readLine(milliseconds(1000)).value_or("<none>").rfind("ok state=", 0), 0U);
  EXPECT_EQ(loop.received().size(), 1U) << "the pipelined second arm went before its reply";
}

}  // namespace
}  // namespace qrecover::daemon::testing
