// qrecover-loop-bench runs qrecoverd's loop on the emulated vehicle and reports what it measured:
// a one-second run (real-time if the host grants it, else not) arms, measures exactly the cycles
// of its duration and prints every row. Behaviour only: no figure is checked against a bound.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "tools/bench_results/LoopBench.hpp"

namespace {

using qrecover::bench::percentilesOf;

TEST(LoopBenchPercentiles, NearestRankOfTheSortedValues) {
  std::vector<std::int64_t> values;
  for (std::int64_t v = 1000; v >= 1; --v) {
    values.push_back(v);
  }
  const auto p = percentilesOf(values);
  EXPECT_EQ(p.min, 1.0);
  EXPECT_EQ(p.median, 500.0);
  EXPECT_EQ(p.p99, 990.0);
  EXPECT_EQ(p.p999, 999.0);
  EXPECT_EQ(p.max, 1000.0);
  EXPECT_EQ(percentilesOf({7}).p999, 7.0);
  EXPECT_EQ(percentilesOf({}).max, 0.0);
}

struct BenchRun {
  int status = -1;
  std::string output;
};

BenchRun runBench(const std::string& arguments) {
  BenchRun run;
  const std::string command = std::string(QRECOVER_LOOP_BENCH) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    return run;
  }
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    run.output.append(buffer.data(), n);
  }
  run.status = pclose(pipe);
  return run;
}

/// The five figures of the row that starts with `name`.
std::vector<double> row(const std::string& output, const std::string& name) {
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind(name, 0) == 0) {
      std::istringstream fields(line.substr(name.size()));
      std::vector<double> values;
      double v = 0;
      while (fields >> v) {
        values.push_back(v);
      }
      return values;
    }
  }
  return {};
}

TEST(LoopBench, OneSecondArmedRunPrintsEveryRow) {
  const BenchRun run = runBench(
      "--duration 1 --no-record --allow-non-realtime --cpu -1 "
      "--telemetry-cpu -1 --phase test");
  ASSERT_EQ(run.status, 0) << run.output;
  // Exactly the duration's cycles at 1 kHz, counted from half a second after arming.
  EXPECT_NE(run.output.find("loop bench, phase test: 1000 cycles"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("armed throughout: yes"), std::string::npos) << run.output;
  for (const char* name :
       {"wake-up lateness", "cycle time", "  shell_report", "  driver", "  estimator", "  detector",
        "  commands", "  esc_receive", "  vehicle", "  modes", "  controller", "  can_send",
        "  ring_push", "  I/O spi_io", "  I/O can_receive_io", "  I/O can_send_io",
        "emulator (not in cycle)"}) {
    const std::vector<double> p = row(run.output, name);
    ASSERT_EQ(p.size(), 5U) << name << "\n" << run.output;
    for (std::size_t i = 1; i < p.size(); ++i) {
      EXPECT_LE(p[i - 1], p[i]) << name;
    }
  }
  // The core did work every cycle: the IMU read samples over SPI, the controller flew the
  // setpoint stream, a RawCommand went out on the bus.
  EXPECT_GT(row(run.output, "cycle time")[0], 0.0);
  for (const char* name :
       {"  driver", "  controller", "  can_send", "  I/O spi_io", "  I/O can_send_io"}) {
    EXPECT_GT(row(run.output, name)[0], 0.0) << name;
  }
  // Nothing failed the vehicle: no stale ESC, no ESC ran into its own command timeout.
  EXPECT_NE(run.output.find("ESC stale events 0, ESC timeouts 0,"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("telemetry: DDS off"), std::string::npos) << run.output;
}

TEST(LoopBench, WithDdsTheTelemetryThreadPublishesEveryBatch) {
  // No reader on this domain: every State_ is counted as unread (the publisher's accounting),
  // one per dds.state_batch (10) cycles of the whole run, warm-up included.
  const BenchRun run = runBench(
      "--duration 1 --no-record --allow-non-realtime --cpu -1 "
      "--telemetry-cpu -1 --phase test --dds --dds-domain 199");
  ASSERT_EQ(run.status, 0) << run.output;
  const auto at = run.output.find("telemetry: DDS on (domain 199");
  ASSERT_NE(at, std::string::npos) << run.output;
  unsigned long long written = 0;
  unsigned long long unread = 0;
  unsigned long long events = 0;
  unsigned long long failures = 0;
  ASSERT_EQ(std::sscanf(run.output.c_str() + run.output.find("): ", at),
                        "): %llu state samples written, %llu unread (no reader), %llu events, "
                        "%llu write failures",
                        &written, &unread, &events, &failures),
            4)
      << run.output;
  EXPECT_GE(written + unread, 100U);  // at least the measured second's 1000 cycles
  EXPECT_GE(events, 1U);              // at least the arming's state change
  EXPECT_EQ(failures, 0U);
}

TEST(LoopBench, RefusesAnUnknownArgument) {
  const BenchRun run = runBench("--no-such-flag");
  ASSERT_TRUE(WIFEXITED(run.status));
  EXPECT_EQ(WEXITSTATUS(run.status), 2);
  EXPECT_NE(run.output.find("usage:"), std::string::npos);
}

}  // namespace
