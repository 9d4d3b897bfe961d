// qrecover-top in a real terminal: tmux runs it against qrecoverd's own DDS publisher
// (top_test_publisher, real Cyclone participants on the loopback interface), and the test reads
// the screen with `tmux capture-pane`: the values shown are the ones published for the cycle
// shown, they change between two captures, the events arrive with their cause names, a stopped
// stream says "no data for", and 'q' ends the program with status 0 and the terminal restored
// (main screen, cursor shown, the same stty settings as before).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "tests/support/Subprocess.hpp"
#include "tests/top/TopTestPattern.hpp"

namespace {

using namespace std::chrono_literals;
using qrecover::testing::runProgram;
using qrecover::testing::Subprocess;

class TopInTmux : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("qrecover-top-test-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    socket_ = "qrecover-top-test-" + std::to_string(getpid());
  }
  void TearDown() override {
    tmux({"kill-server"});
    std::filesystem::remove_all(dir_);
  }

  qrecover::testing::RunResult tmux(std::vector<std::string> args) const {
    args.insert(args.begin(), {"/usr/bin/tmux", "-L", socket_});
    return runProgram(args, 10s);
  }
  std::string capture() const { return tmux({"capture-pane", "-p", "-t", "top"}).output; }
  std::string paneFlag(const std::string& flag) const {
    std::string out = tmux({"display-message", "-p", "-t", "top", "#{" + flag + "}"}).output;
    return out.substr(0, out.find('\n'));
  }
  /// The screen once it contains `text`, or nothing within `timeout`.
  std::optional<std::string> waitForScreen(const std::string& text,
                                           std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      std::string screen = capture();
      if (screen.find(text) != std::string::npos) {
        return screen;
      }
      std::this_thread::sleep_for(100ms);
    }
    return std::nullopt;
  }

  /// The pane's shell: the tty settings before and after `command`, and its exit status shown.
  std::string shellAround(const std::string& command) const {
    return "stty -g > " + (dir_ / "stty.before").string() + "; " + command +
           "; echo \"top exited $?\"; stty -g > " + (dir_ / "stty.after").string() + "; sleep 60";
  }

  /// After qrecover-top ended: status 0, the main screen back, the cursor shown and the tty as it
  /// was before; the screen.
  std::string expectExitedAndRestored() const {
    const auto after = waitForScreen("top exited", 10s);
    EXPECT_TRUE(after) << capture();
    if (!after) {
      return {};
    }
    EXPECT_NE(after->find("top exited 0"), std::string::npos) << *after;
    EXPECT_EQ(paneFlag("alternate_on"), "0");
    EXPECT_EQ(paneFlag("cursor_flag"), "1");
    std::string after_text;
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (after_text.empty() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(50ms);  // the shell writes stty.after right after the echo
      std::ifstream restored(dir_ / "stty.after");
      std::getline(restored, after_text);
    }
    std::ifstream before(dir_ / "stty.before");
    std::string before_text;
    std::getline(before, before_text);
    EXPECT_FALSE(before_text.empty());
    EXPECT_EQ(after_text, before_text);
    return *after;
  }

  std::filesystem::path dir_;
  std::string socket_;
};

struct Shown {
  std::uint64_t cycle = 0;
  double roll_deg = 0.0;
  int command[4] = {};
  int rpm[4] = {};
};

/// The cycle and the values qrecover-top shows for it; fails the test if a line is missing.
Shown parseScreen(const std::string& screen) {
  Shown shown;
  std::smatch m;
  EXPECT_TRUE(std::regex_search(screen, m, std::regex(R"(cycle (\d+))"))) << screen;
  if (!m.empty()) {
    shown.cycle = std::stoull(m[1]);
  }
  EXPECT_TRUE(std::regex_search(screen, m, std::regex(R"(roll\s+([+-]\d+\.\d) deg)"))) << screen;
  if (!m.empty()) {
    shown.roll_deg = std::stod(m[1]);
  }
  const std::regex motor(R"(^\s+([1-4])\s+\[[#.]+\]\s+(\d+)\s+\[[#.]+\]\s+(\d+))");
  std::istringstream lines(screen);
  int found = 0;
  for (std::string line; std::getline(lines, line);) {
    if (std::regex_search(line, m, motor)) {
      const int i = std::stoi(m[1]) - 1;
      shown.command[i] = std::stoi(m[2]);
      shown.rpm[i] = std::stoi(m[3]);
      ++found;
    }
  }
  EXPECT_EQ(found, 4) << screen;
  return shown;
}

void expectPatternOf(const Shown& shown, const std::string& screen) {
  using namespace qrecover::testing;
  EXPECT_DOUBLE_EQ(shown.roll_deg, patternRollDeg(shown.cycle)) << screen;
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(shown.command[i], patternCommand(shown.cycle, i)) << "motor " << i + 1 << "\n"
                                                                << screen;
    EXPECT_EQ(shown.rpm[i], patternRpm(shown.cycle, i)) << "motor " << i + 1 << "\n" << screen;
  }
}

TEST_F(TopInTmux, ShowsTheLiveValuesPublishedAndRestoresTheTerminalOnQ) {
  const std::string domain = std::to_string(200 + getpid() % 30);
  Subprocess publisher({TOP_TEST_PUBLISHER_PATH, domain}, (dir_ / "publisher.log").string());
  ASSERT_TRUE(publisher.waitForOutput("publishing", 10s)) << publisher.output();

  const std::string shell =
      shellAround(std::string(QRECOVER_TOP_PATH) + " --domain " + domain + " --interface lo");
  ASSERT_EQ(
      tmux({"new-session", "-d", "-s", "top", "-x", "110", "-y", "40", "sh", "-c", shell}).status,
      0);

  // The first frame with data, then another a second later: both true to the cycle they show.
  const auto first = waitForScreen("roll", 20s);
  ASSERT_TRUE(first) << capture();
  EXPECT_EQ(paneFlag("alternate_on"), "1");
  const Shown a = parseScreen(*first);
  expectPatternOf(a, *first);
  std::this_thread::sleep_for(1500ms);
  const std::string second = capture();
  const Shown b = parseScreen(second);
  expectPatternOf(b, second);
  EXPECT_GT(b.cycle, a.cycle + 500) << "the cycle shown did not advance:\n" << second;
  EXPECT_NE(*first, second);
  EXPECT_NE(second.find("vehicle ARMED"), std::string::npos) << second;
  EXPECT_NE(second.find("qrecoverd 0.1.0"), std::string::npos) << second;   // Info_
  EXPECT_NE(second.find("loop      period"), std::string::npos) << second;  // Health_

  // The events with their cause names (a mode change every 1000 cycles).
  EXPECT_TRUE(waitForScreen("state_changed DISARMED -> ARMED (operator)", 5s)) << capture();
  EXPECT_TRUE(waitForScreen("mode_changed NORMAL -> RECOVERY (guard_holds)", 5s)) << capture();
  EXPECT_TRUE(waitForScreen("mode_changed RECOVERY -> NORMAL (target_reached)", 5s)) << capture();

  // The stream stops: the dashboard says so.
  publisher.signal(SIGTERM);
  EXPECT_EQ(publisher.wait(10s), 0);
  EXPECT_TRUE(waitForScreen("state_lite: no data for", 5s)) << capture();

  // 'q': status 0, back on the main screen with the cursor shown and the tty as it was.
  tmux({"send-keys", "-t", "top", "q"});
  const std::string after = expectExitedAndRestored();
  EXPECT_EQ(after.find("roll"), std::string::npos) << "the dashboard is still on screen\n" << after;
}

TEST_F(TopInTmux, SigtermRestoresTheTerminalToo) {
  const std::string domain = std::to_string(200 + getpid() % 30);
  const std::string pid_file = (dir_ / "top.pid").string();
  const std::string shell =
      shellAround("sh -c 'echo $$ > " + pid_file + "; exec " + QRECOVER_TOP_PATH + " --domain " +
                  domain + " --interface lo'");
  ASSERT_EQ(
      tmux({"new-session", "-d", "-s", "top", "-x", "90", "-y", "30", "sh", "-c", shell}).status,
      0);
  ASSERT_TRUE(waitForScreen("waiting for rt/qrecover/state_lite", 10s)) << capture();
  EXPECT_EQ(paneFlag("alternate_on"), "1");
  EXPECT_EQ(paneFlag("cursor_flag"), "0");
  std::ifstream pid_in(pid_file);
  pid_t pid = 0;
  pid_in >> pid;
  ASSERT_GT(pid, 0);
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  expectExitedAndRestored();
}

}  // namespace
