// The command server end to end over raw sockets: the socket file's life, framing, several
// clients, and the replies when the loop is busy, silent or has not reported yet.
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>

#include <cstring>
#include <fstream>

#include "daemon/core/LoopCore.hpp"
#include "tests/command/ServerFixture.hpp"

namespace qrecover::daemon::testing {
namespace {

using std::chrono::milliseconds;

bool startsWith(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

using CommandServerTest = ServerFixture;

TEST_F(CommandServerTest, CreatesTheSocketForItsGroupWithMode0660) {
  loop.start();
  startServer();
  struct stat st {};
  ASSERT_EQ(::lstat(socket.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 07777, 0660U);
  EXPECT_EQ(st.st_gid, 0U);  // group "root"
  EXPECT_TRUE(server->groupAccess());
  EXPECT_EQ(warnings(), "");
}

TEST_F(CommandServerTest, CreatesMissingDirectories) {
  socket = dir / "run/qrecoverd/control.sock";
  loop.start();
  startServer();
  struct stat st {};
  ASSERT_EQ(::stat((dir / "run/qrecoverd").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0755U);
  EXPECT_TRUE(startsWith(requestLine(socket, "status"), "ok state=disarmed"));
}

TEST_F(CommandServerTest, FallsBackToMode0600WhenTheGroupDoesNotExist) {
  loop.start();
  startServer(commandConfig("qrecover-test-no-such-group"));
  struct stat st {};
  ASSERT_EQ(::lstat(socket.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600U);
  EXPECT_FALSE(server->groupAccess());
  EXPECT_NE(warnings().find("group 'qrecover-test-no-such-group' does not exist"),
            std::string::npos)
      << warnings();
  EXPECT_NE(warnings().find("mode 0600"), std::string::npos) << warnings();
  EXPECT_TRUE(startsWith(requestLine(socket, "status"), "ok state=")) << "root is still let in";
}

TEST_F(CommandServerTest, ReplacesAStaleSocketFile) {
  {
    // A socket file nobody listens on, as a daemon that died leaves it.
    const Fd stale(::socket(AF_UNIX, SOCK_STREAM, 0));
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strcpy(address.sun_path, socket.c_str());
    ASSERT_EQ(::bind(stale.get(), reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
  }
  loop.start();
  startServer();
  EXPECT_TRUE(startsWith(requestLine(socket, "status"), "ok state="));
}

TEST_F(CommandServerTest, RefusesToReplaceALiveSocket) {
  loop.start();
  startServer();
  CommandServer second(commandConfig(), ring, board, {.warn = [](const std::string&) {}});
  try {
    second.start();
    FAIL() << "a second server started on a live socket";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("another process is serving it"), std::string::npos)
        << error.what();
    EXPECT_NE(std::string(error.what()).find(socket.string()), std::string::npos) << error.what();
  }
  EXPECT_TRUE(startsWith(requestLine(socket, "status"), "ok state=")) << "the first still serves";
}

TEST_F(CommandServerTest, RefusesToReplaceAFileThatIsNotASocket) {
  std::ofstream(socket) << "precious";
  CommandServer server_on_file(commandConfig(), ring, board, {.warn = [](const std::string&) {}});
  EXPECT_THROW(server_on_file.start(), std::runtime_error);
  std::ifstream in(socket);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
}

TEST_F(CommandServerTest, StopRemovesTheSocketFile) {
  loop.start();
  startServer();
  ASSERT_TRUE(std::filesystem::exists(socket));
  server->stop();
  EXPECT_FALSE(std::filesystem::exists(socket));
  server->stop();  // idempotent
}

TEST_F(CommandServerTest, StopLeavesAFileThatIsNoLongerItsSocket) {
  loop.start();
  startServer();
  std::filesystem::remove(socket);
  std::ofstream(socket) << "someone else's";
  server->stop();
  EXPECT_TRUE(std::filesystem::exists(socket));
}

TEST_F(CommandServerTest, AnswersPipelinedRequestsInOrder) {
  loop.start();
  startServer();
  RawClient client(socket);
  client.send("status\narm\nlaunch\nstatus\n");
  EXPECT_TRUE(startsWith(client.readLine().value_or(""), "ok state=disarmed"));
  EXPECT_EQ(client.readLine(), "ok armed");
  EXPECT_TRUE(startsWith(client.readLine().value_or(""), "error unknown request 'launch'"));
  EXPECT_TRUE(startsWith(client.readLine().value_or(""), "ok state=armed armed=yes"));
}

TEST_F(CommandServerTest, AnswersAnOverlongLineOnceAndCarriesOn) {
  loop.start();
  startServer();
  RawClient client(socket);
  // In pieces, so that the server sees it grow past the limit before its end arrives.
  for (int i = 0; i < 5; ++i) {
    client.send(std::string(100, 'x'));
    std::this_thread::sleep_for(milliseconds(5));
  }
  client.send("\nstatus\n");
  EXPECT_EQ(client.readLine(), "error line too long (max 128 bytes)");
  EXPECT_TRUE(startsWith(client.readLine().value_or(""), "ok state="));
  EXPECT_EQ(client.readLine(milliseconds(100)), std::nullopt) << "one reply per request";
}

TEST_F(CommandServerTest, AnswersALastRequestWithoutItsNewline) {
  loop.start();
  startServer();
  RawClient client(socket);
  client.send("arm");
  client.shutdownWrite();
  EXPECT_EQ(client.readLine(), "ok armed");
  EXPECT_EQ(client.readLine(), std::nullopt);
}

TEST_F(CommandServerTest, AnswersBadBytesWithAnError) {
  loop.start();
  startServer();
  RawClient client(socket);
  client.send(std::string("ar\0m\n", 5));
  EXPECT_EQ(client.readLine(), "error invalid byte 0x00 at column 3");
  client.send("\n");
  EXPECT_EQ(client.readLine(), "error empty request");
  EXPECT_EQ(server->stats().requests.bad_requests, 2U);
}

TEST_F(CommandServerTest, ServesSeveralClientsAtOnce) {
  loop.start();
  startServer();
  RawClient a(socket);
  RawClient b(socket);
  RawClient c(socket);
  c.send("status\n");
  a.send("arm\n");
  EXPECT_TRUE(startsWith(c.readLine().value_or(""), "ok state="));
  EXPECT_EQ(a.readLine(), "ok armed");
  b.send("arm\n");
  EXPECT_EQ(b.readLine(), "refused already-armed: already armed");
  a.send("kill\n");
  EXPECT_EQ(a.readLine(), "ok killed");
  EXPECT_EQ(server->stats().connections, 3U);
}

TEST_F(CommandServerTest, GivesTheSlotOfTheClientIdleLongestToANewConnection) {
  loop.start();
  startServer(commandConfig(), CommandServerOptions{.max_clients = 2, .warn = {}});
  RawClient a(socket);
  a.send("status\n");  // surely accepted before b, and so idle longer
  ASSERT_TRUE(a.readLine().has_value());
  RawClient b(socket);
  b.send("status\n");
  ASSERT_TRUE(b.readLine().has_value());
  RawClient c(socket);
  c.send("kill\n");
  EXPECT_EQ(c.readLine(), "ok killed");
  EXPECT_EQ(a.readLine(), "error closed: idle, and a new connection needed the slot");
  EXPECT_EQ(a.readLine(), std::nullopt);
  b.send("status\n");
  EXPECT_TRUE(startsWith(b.readLine().value_or(""), "ok state=killed"));
  EXPECT_EQ(server->stats().evicted_idle, 1U);
  EXPECT_EQ(server->stats().rejected_too_many, 0U);
}

TEST_F(CommandServerTest, TurnsAwayANewClientOnlyWhenEveryClientHasARequestInFlight) {
  loop.setAnswering(false);
  loop.start();
  startServer(
      commandConfig(),
      CommandServerOptions{.reply_timeout = milliseconds(3000), .max_clients = 2, .warn = {}});
  RawClient a(socket);
  RawClient b(socket);
  a.send("arm\n");
  b.send("arm\n");
  ASSERT_TRUE(loop.waitForCommands(2, milliseconds(2000)));
  RawClient c(socket);
  EXPECT_EQ(c.readLine(), "error too many clients");
  EXPECT_EQ(c.readLine(), std::nullopt);
  EXPECT_EQ(server->stats().rejected_too_many, 1U);
  EXPECT_EQ(server->stats().evicted_idle, 0U);
}

TEST_F(CommandServerTest, ClosesAClientIdleForTheIdleTimeout) {
  loop.start();
  startServer(commandConfig(), CommandServerOptions{.idle_timeout = milliseconds(50), .warn = {}});
  RawClient idle(socket);
  idle.send("sta");  // half a request is not activity enough to keep the slot forever
  EXPECT_EQ(idle.readLine(), "error closed: idle too long");
  EXPECT_EQ(idle.readLine(), std::nullopt);
  EXPECT_EQ(server->stats().closed_idle, 1U);
}

TEST_F(CommandServerTest, GivesEveryCommandAFreshRequestId) {
  loop.start();
  startServer();
  RawClient client(socket);
  client.send("arm\nsetpoint 1 0 0 0 0.5\ndisarm\nkill\n");
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(client.readLine().has_value());
  }
  ASSERT_TRUE(loop.waitForCommands(4, milliseconds(2000)));
  const std::vector<Command> received = loop.received();
  ASSERT_EQ(received.size(), 4U);
  const CommandKind kinds[] = {CommandKind::kArm, CommandKind::kSetpoint, CommandKind::kDisarm,
                               CommandKind::kKill};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(received[i].kind, kinds[i]);
    EXPECT_NE(received[i].request_id, 0U);
    if (i > 0) {
      EXPECT_GT(received[i].request_id, received[i - 1].request_id);
    }
  }
  EXPECT_EQ(received[1].attitude_wxyz, (std::array<float, 4>{1.0F, 0.0F, 0.0F, 0.0F}));
  EXPECT_EQ(received[1].collective_thrust, 0.5F);
}

TEST_F(CommandServerTest, ShowsTheSetpointStreamInTheStatus) {
  loop.start();
  startServer();
  RawClient client(socket);
  client.send("setpoint 0 1 0 0 0.25\n");
  EXPECT_EQ(client.readLine(), "ok");
  ASSERT_TRUE(loop.waitForCommands(1, milliseconds(2000)));
  client.send("status\n");
  const std::string status = client.readLine().value_or("");
  EXPECT_NE(status.find(" setpoint=active attitude=0,1,0,0 thrust=0.25 setpoint_age_ms="),
            std::string::npos)
      << status;
  EXPECT_EQ(status.find("setpoint_age_ms=-"), std::string::npos) << status;
}

TEST_F(CommandServerTest, KeepsRoomInTheRingForKill) {
  startServer();  // no loop: nothing drains the ring
  RawClient client(socket);
  const std::size_t budget = LoopCore::kMaxCommandsPerCycle;
  std::string burst;
  for (std::size_t i = 0; i <= budget; ++i) {
    burst += "setpoint 1 0 0 0 0.5\n";
  }
  client.send(burst);
  for (std::size_t i = 0; i < budget; ++i) {
    ASSERT_EQ(client.readLine(), "ok") << "setpoint " << i;
  }
  EXPECT_EQ(client.readLine(), "error busy") << "one loop cycle's worth is queued already";
  client.send("arm\n");
  EXPECT_EQ(client.readLine(), "error busy");
  client.send("kill\n");
  loop.start();  // drains the ring: the kill, queued behind the setpoints, is answered
  EXPECT_EQ(client.readLine(), "ok killed");
  EXPECT_EQ(server->stats().requests.busy, 2U);
  ASSERT_TRUE(loop.waitForCommands(budget + 1, milliseconds(2000)));
  EXPECT_EQ(loop.received().back().kind, CommandKind::kKill);
}

TEST_F(CommandServerTest, TimesOutWhenTheLoopDoesNotAnswer) {
  loop.setAnswering(false);
  loop.start();
  startServer(commandConfig(),
              CommandServerOptions{.reply_timeout = milliseconds(100), .warn = {}});
  RawClient client(socket);
  const auto started = std::chrono::steady_clock::now();
  client.send("arm\n");
  EXPECT_EQ(client.readLine(), "error timeout");
  EXPECT_GE(std::chrono::steady_clock::now() - started, milliseconds(100));
  EXPECT_EQ(server->stats().requests.timeouts, 1U);
  // A late answer to the old id must not be taken for the next request's.
  loop.setAnswering(true);
  client.send("arm\n");
  EXPECT_EQ(client.readLine(), "ok armed");
}

TEST_F(CommandServerTest, SaysSoBeforeTheLoopHasReported) {
  loop.start(/*publish_first_cycle=*/false);
  startServer();
  EXPECT_EQ(requestLine(socket, "status"),
            "error no status yet: the loop has not reported a cycle");
}

}  // namespace
}  // namespace qrecover::daemon::testing
