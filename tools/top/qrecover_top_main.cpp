// qrecover-top: a live terminal dashboard of qrecoverd over DDS (docs/TELEMETRY.md): vehicle
// state and mode, attitude, rates, motor commands and ESC speeds as bars, battery, loop
// statistics, fault counters and the last events, redrawn in place ten times a second.
//
//   qrecover-top [--config FILE] [--domain N] [--interface IF] [--events N] [--rpm-max RPM]
//                [--once [--timeout S] [--width N]]
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "config/Config.hpp"
#include "config/ConfigReport.hpp"
#include "telemetry/DdsPublisher.hpp"
#include "tools/cli/CommandLine.hpp"
#include "tools/top/DashboardRender.hpp"
#include "tools/top/Terminal.hpp"
#include "tools/top/TopSubscriber.hpp"

namespace {

using qrecover::top::DashboardSnapshot;
using qrecover::top::Terminal;

constexpr const char* kDefaultConfig = "/etc/qrecover/qrecoverd.toml";

const char* const kUsage =
    "usage: qrecover-top [--config FILE] [--domain N] [--interface IF] [--events N]\n"
    "                    [--rpm-max RPM] [--once [--timeout S] [--width N]]\n"
    "\n"
    "A live dashboard of qrecoverd over DDS (rt/qrecover/state_lite, event, health, info):\n"
    "vehicle state and mode, attitude, rates, motors, battery, loop statistics, fault\n"
    "counters and the last events. q or Ctrl-C quits.\n"
    "\n"
    "  --config FILE   the daemon's configuration: its [dds] domain_id and interface\n"
    "                  (default /etc/qrecover/qrecoverd.toml if it exists, else the\n"
    "                  embedded defaults: domain 0 on lo); CYCLONEDDS_URI applies as for\n"
    "                  the daemon\n"
    "  --domain N      the DDS domain id, over the config's\n"
    "  --interface IF  the network interface, over the config's (\"\": CYCLONEDDS_URI's)\n"
    "  --events N      events shown (default 8)\n"
    "  --rpm-max RPM   ESC speed of a full bar (default 40000)\n"
    "  --once          print one frame once the first state_lite sample arrived, and exit\n"
    "                  (1 if none within --timeout S, default 10)\n"
    "  --width N       columns of the --once frame (default: the terminal's, else 100)\n";

std::int64_t monotonicNs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

struct Options {
  std::string config_path;
  double domain = -1.0;
  bool interface_given = false;
  std::string interface;
  double events = 8.0;
  double rpm_max = 40000.0;
  bool once = false;
  double timeout_s = 10.0;
  double width = 0.0;
};

// The command line into `options`; the exit status when the program is not to go on.
std::optional<int> parseCommandLine(int argc, char** argv, Options& options) {
  using qrecover::cli::within;
  CLI::App app{"qrecover-top"};
  app.add_flag("--once", options.once);
  app.add_option("--config", options.config_path);
  const CLI::Option* interface = app.add_option("--interface", options.interface);
  app.add_option("--domain", options.domain)->check(within(0, 232));  // Cyclone's domain ids
  app.add_option("--events", options.events)->check(within(1, 100));
  app.add_option("--rpm-max", options.rpm_max)->check(within(100, 1e6));
  app.add_option("--timeout", options.timeout_s)->check(within(0.1, 3600));
  app.add_option("--width", options.width)->check(within(20, 1000));
  const qrecover::cli::Parsed parsed = qrecover::cli::parse(app, argc, argv);
  options.interface_given = interface->count() > 0;
  return qrecover::cli::stopStatus(parsed, "qrecover-top", kUsage);
}

// Prints one frame after the first state_lite sample (and a short wait for the latched topics).
int runOnce(qrecover::top::TopSubscriber& subscriber, DashboardSnapshot& snapshot,
            const Options& options) {
  const std::int64_t deadline = monotonicNs() + static_cast<std::int64_t>(options.timeout_s * 1e9);
  std::int64_t first_ns = 0;
  while (!Terminal::quitRequested()) {
    const std::int64_t now = monotonicNs();
    subscriber.poll(snapshot, now);
    if (snapshot.cycle && first_ns == 0) {
      first_ns = now;
    }
    // Health_ and Info_ are latched and arrive within a moment of matching.
    if (first_ns != 0 && (now - first_ns > 300'000'000 || (snapshot.health && snapshot.info))) {
      break;
    }
    if (first_ns == 0 && now > deadline) {
      std::fprintf(stderr, "qrecover-top: no data on rt/qrecover/state_lite (%s) within %.0f s\n",
                   snapshot.source.c_str(), options.timeout_s);
      return 1;
    }
    timespec pause{0, 20'000'000};
    nanosleep(&pause, nullptr);
  }
  snapshot.now_ns = monotonicNs();
  const int width = options.width > 0 ? static_cast<int>(options.width)
                                      : (isatty(STDOUT_FILENO) != 0 ? Terminal::width() : 100);
  for (const std::string& line : qrecover::top::renderDashboard(snapshot, width)) {
    std::printf("%s\n", line.c_str());
  }
  return snapshot.cycle ? 0 : 1;
}

int runLive(qrecover::top::TopSubscriber& subscriber, DashboardSnapshot& snapshot,
            const Terminal& terminal) {
  constexpr int kFrameMs = 100;
  std::int64_t next_frame = 0;
  while (!Terminal::quitRequested()) {
    const int key = terminal.readKey(kFrameMs / 4);
    if (key == 'q' || key == 'Q' || key == 3) {  // 3: Ctrl-C if it arrives as a key
      break;
    }
    const std::int64_t now = monotonicNs();
    subscriber.poll(snapshot, now);
    if (now >= next_frame) {
      snapshot.now_ns = now;
      terminal.draw(qrecover::top::renderDashboard(snapshot, Terminal::width()));
      next_frame = now + kFrameMs * 1'000'000;
    }
  }
  return 0;
}

int run(Options& options) {
  qrecover::config::Config config = qrecover::config::defaults();
  std::string config_path = options.config_path;
  if (config_path.empty() && std::filesystem::exists(kDefaultConfig)) {
    config_path = kDefaultConfig;
  }
  if (!config_path.empty()) {
    const auto loaded = qrecover::config::loadFileOrReport(config_path, stderr, "qrecover-top");
    if (!loaded) {
      return 1;
    }
    config = *loaded;
  }
  qrecover::telemetry::DdsPublisherOptions dds =
      qrecover::telemetry::ddsPublisherOptionsFrom(config);
  if (options.domain >= 0) {
    dds.domain_id = static_cast<std::uint32_t>(options.domain);
  }
  if (options.interface_given) {
    dds.interface = options.interface;
  }

  qrecover::telemetry::DdsParticipant participant(dds.domain_id, dds.interface,
                                                  qrecover::telemetry::DdsRole::kReader);
  if (!participant.ok()) {
    std::fprintf(stderr, "qrecover-top: %s\n", participant.error().c_str());
    return 1;
  }
  qrecover::top::TopSubscriber subscriber(participant.handle());
  if (!subscriber.ok()) {
    std::fprintf(stderr, "qrecover-top: %s\n", subscriber.error().c_str());
    return 1;
  }
  DashboardSnapshot snapshot;
  snapshot.source = "domain " + std::to_string(dds.domain_id) + " on " +
                    (dds.interface.empty() ? std::string("CYCLONEDDS_URI") : dds.interface);
  snapshot.max_events = static_cast<std::size_t>(options.events);
  snapshot.rpm_full_scale = options.rpm_max;

  Terminal::installSignalHandlers();
  if (options.once) {
    return runOnce(subscriber, snapshot, options);  // plain output: no terminal taken over
  }
  Terminal terminal;
  if (!terminal.interactive()) {
    std::fprintf(stderr, "qrecover-top: stdin and stdout must be a terminal (or use --once)\n");
    return 2;
  }
  return runLive(subscriber, snapshot, terminal);
}

}  // namespace

int main(int argc, char** argv) {
  return qrecover::cli::parseThenRun(argc, argv, parseCommandLine, run);
}
