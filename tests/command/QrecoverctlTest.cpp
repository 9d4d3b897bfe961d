// qrecoverctl run as the operator runs it, against a server in a temp dir with a fake loop:
// the round trips, the setpoint stream and the exit statuses (0 ok, 1 refused, 2 usage,
// 3 unreachable).
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "tests/command/ServerFixture.hpp"

namespace qrecover::daemon::testing {
namespace {

using std::chrono::milliseconds;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class Qrecoverctl : public ServerFixture {
 protected:
  ProcessResult ctl(std::vector<std::string> args, const std::string& input = "") {
    args.insert(args.begin(), {"--socket", socket.string()});
    return runCtl(args, input);
  }
};

TEST_F(Qrecoverctl, ArmsDisarmsAndKills) {
  loop.start();
  startServer();
  ProcessResult r = ctl({"arm"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "armed\n");
  r = ctl({"status"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "state=armed\narmed=yes\n")) << r.out;
  r = ctl({"disarm"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "disarmed\n");
  r = ctl({"kill"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "killed\n");

  const std::vector<Command> received = loop.received();
  ASSERT_EQ(received.size(), 3U);
  EXPECT_EQ(received[0].kind, CommandKind::kArm);
  EXPECT_EQ(received[1].kind, CommandKind::kDisarm);
  EXPECT_EQ(received[2].kind, CommandKind::kKill);
}

TEST_F(Qrecoverctl, PrintsTheReasonOfARefusalAndExits1) {
  loop.start();
  startServer();
  loop.setEscStaleMask(0b0100);
  ProcessResult r = ctl({"arm"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "qrecoverctl: arm refused: esc-stale: motor 3 reports no status\n");
  EXPECT_EQ(r.out, "");

  loop.setEscStaleMask(0);
  ASSERT_EQ(ctl({"kill"}).exit_code, 0);
  r = ctl({"arm"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "qrecoverctl: arm refused: killed: kill is latched: disarm first\n");
  ASSERT_EQ(ctl({"disarm"}).exit_code, 0);
  EXPECT_EQ(ctl({"arm"}).exit_code, 0);
}

TEST_F(Qrecoverctl, PrintsTheStatusOneKeyPerLine) {
  loop.start();
  startServer();
  const ProcessResult r = ctl({"status"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* line :
       {"state=disarmed\n", "armed=no\n", "esc_stale_mask=0x00\n", "rpm=0,0,0,0\n",
        "setpoint=none\n", "setpoint_age_ms=-\n", "late=7\n", "missed=2\n"}) {
    EXPECT_TRUE(contains(r.out, line)) << line << " not in\n" << r.out;
  }
  EXPECT_FALSE(contains(r.out, " ")) << r.out;
}

TEST_F(Qrecoverctl, StreamsSetpointsAtTheRateForTheDuration) {
  loop.start();
  startServer();
  const auto started = std::chrono::steady_clock::now();
  const ProcessResult r =
      ctl({"setpoint", "--roll", "10", "--thrust", "0.5", "--rate", "100", "--duration", "0.2"});
  const auto took = std::chrono::steady_clock::now() - started;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "sent 20 setpoints")) << r.out;
  // 20 samples 10 ms apart: the last one leaves 190 ms after the first.
  EXPECT_GE(took, milliseconds(190));
  ASSERT_TRUE(loop.waitForCommands(20, milliseconds(2000)));
  const std::vector<Command> received = loop.received();
  ASSERT_EQ(received.size(), 20U);
  const double half = 5.0 * std::numbers::pi / 180.0;
  for (const Command& c : received) {
    EXPECT_EQ(c.kind, CommandKind::kSetpoint);
    EXPECT_NEAR(c.attitude_wxyz[0], std::cos(half), 1e-6);
    EXPECT_NEAR(c.attitude_wxyz[1], std::sin(half), 1e-6);
    EXPECT_NEAR(c.attitude_wxyz[2], 0.0, 1e-6);
    EXPECT_NEAR(c.attitude_wxyz[3], 0.0, 1e-6);
    EXPECT_EQ(c.collective_thrust, 0.5F);
  }
}

TEST_F(Qrecoverctl, StreamsSetpointLinesFromStdin) {
  loop.start();
  startServer();
  const ProcessResult r = ctl({"setpoint", "--stdin"},
                              "# w x y z thrust\n"
                              "1 0 0 0 0.1\n"
                              "\n"
                              "setpoint 0 0 0 1 0.2\n"
                              "  0 1 0 0 0.3\r\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "sent 3 setpoints\n");
  ASSERT_TRUE(loop.waitForCommands(3, milliseconds(2000)));
  const std::vector<Command> received = loop.received();
  ASSERT_EQ(received.size(), 3U);
  EXPECT_EQ(received[0].collective_thrust, 0.1F);
  EXPECT_EQ(received[1].attitude_wxyz, (std::array<float, 4>{0.0F, 0.0F, 0.0F, 1.0F}));
  EXPECT_EQ(received[2].attitude_wxyz, (std::array<float, 4>{0.0F, 1.0F, 0.0F, 0.0F}));
}

TEST_F(Qrecoverctl, SendsNothingButSetpointsFromStdin) {
  loop.start();
  startServer();
  ProcessResult r = ctl({"setpoint", "--stdin"}, "arm\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "stdin line 1: setpoint needs 5 numbers")) << r.err;
  r = ctl({"setpoint", "--stdin"}, "1 0 0 0 0.5\n1 0 0 0 nan\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "stdin line 2: setpoint: 'nan' is not finite")) << r.err;
  std::this_thread::sleep_for(milliseconds(50));
  const std::vector<Command> received = loop.received();
  ASSERT_EQ(received.size(), 1U);
  EXPECT_EQ(received[0].kind, CommandKind::kSetpoint);
}

TEST_F(Qrecoverctl, ReportsDaemonErrorsWithExit1) {
  loop.setAnswering(false);
  loop.start();
  startServer(commandConfig(),
              CommandServerOptions{.reply_timeout = milliseconds(100), .warn = {}});
  const ProcessResult r = ctl({"arm"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "qrecoverctl: arm: qrecoverd says: timeout\n");
}

TEST_F(Qrecoverctl, ReportsBusyWithExit1) {
  startServer();  // no loop behind the ring
  const ProcessResult stream =
      ctl({"setpoint", "--thrust", "0.5", "--rate", "1000", "--duration", "0.1"});
  EXPECT_EQ(stream.exit_code, 1);
  EXPECT_EQ(stream.err, "qrecoverctl: setpoint: qrecoverd says: busy\n");
  EXPECT_EQ(ctl({"arm"}).err, "qrecoverctl: arm: qrecoverd says: busy\n");
  // Kill has the room that the setpoints may not take: queued, it waits for the loop.
  EXPECT_EQ(ctl({"kill"}).err, "qrecoverctl: kill: qrecoverd says: timeout\n");
}

TEST_F(Qrecoverctl, ReportsAnUnreachableDaemonWithExit3) {
  socket = dir / "no-daemon.sock";
  ProcessResult r = ctl({"status"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(contains(
      r.err, "cannot reach qrecoverd at " + socket.string() + ": No such file or directory"))
      << r.err;

  loop.start();
  startServer();
  server->stop();  // the daemon went away: its socket with it
  r = ctl({"arm"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(contains(r.err, socket.string())) << r.err;
}

TEST_F(Qrecoverctl, ExplainsUsageErrorsWithExit2) {
  const std::vector<std::vector<std::string>> bad = {
      {},
      {"launch"},
      {"arm", "kill"},
      {"arm", "--roll", "5"},
      {"setpoint"},
      {"setpoint", "--thrust", "0.5"},
      {"setpoint", "--thrust", "1.5", "--duration", "1"},
      {"setpoint", "--thrust", "0.5", "--duration", "0"},
      {"setpoint", "--thrust", "0.5", "--duration", "1", "--rate", "0"},
      {"setpoint", "--thrust", "nan", "--duration", "1"},
      {"setpoint", "--thrust", "0.5", "--duration", "1", "--pitch", "91"},
      {"setpoint", "--stdin", "--thrust", "0.5"},
      {"status", "--socket"},
      {"status", "--frobnicate", "1"},
      {"status", "--socket", "/" + std::string(200, 's')},
  };
  for (const auto& args : bad) {
    const ProcessResult r = runCtl(args);
    std::string joined;
    for (const std::string& a : args) {
      joined += a + " ";
    }
    EXPECT_EQ(r.exit_code, 2) << joined << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "usage: qrecoverctl")) << joined << "\n" << r.err;
  }
}

TEST_F(Qrecoverctl, NamesTheOptionOfABadValue) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"setpoint", "--thrust", "1.5", "--duration", "1"},
       "--thrust: 1.5 is not a number in [0, 1]"},
      {{"setpoint", "--thrust", "0.5", "--duration", "0"},
       "--duration: 0 is not a number in (0, 3600]"},
      {{"setpoint", "--thrust", "0.5", "--duration", "1", "--pitch=-91"}, "--pitch: -91"},
      {{"status", "--socket"}, "--socket"},
      {{"status", "--frobnicate", "1"}, "--frobnicate"},
  };
  for (const auto& [args, message] : cases) {
    const ProcessResult r = runCtl(args);
    EXPECT_EQ(r.exit_code, 2) << message;
    EXPECT_TRUE(contains(r.err, message)) << message << "\n" << r.err;
  }
}

TEST_F(Qrecoverctl, DocumentsItselfWithHelp) {
  const ProcessResult r = runCtl({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* part :
       {"--socket PATH", "status|arm|disarm|kill", "--roll DEG", "--thrust", "--rate HZ",
        "--duration S", "--stdin", "Exit status", "/run/qrecoverd/control.sock"}) {
    EXPECT_TRUE(contains(r.out, part)) << part;
  }
}

}  // namespace
}  // namespace qrecover::daemon::testing
