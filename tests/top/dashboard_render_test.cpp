// qrecover-top's frame from a snapshot: the values appear as numbers a person reads (degrees,
// deg/s, volts), the bars scale with the command and the speed and with the terminal's width,
// no line is wider than the terminal, events carry their cause names, and a silent stream says
// "no data for".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "tools/top/DashboardRender.hpp"

namespace {

using qrecover::top::bar;
using qrecover::top::DashboardSnapshot;
using qrecover::top::renderDashboard;

constexpr double kPi = 3.14159265358979323846;

std::string joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) {
    text += line + "\n";
  }
  return text;
}

std::string lineWith(const std::vector<std::string>& lines, const std::string& text) {
  for (const std::string& line : lines) {
    if (line.find(text) != std::string::npos) {
      return line;
    }
  }
  return {};
}

std::size_t count(const std::string& text, char c) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), c));
}

DashboardSnapshot flying() {
  DashboardSnapshot s;
  s.source = "domain 0 on lo";
  s.now_ns = 10'000'000'000;
  qrecover::telemetry::CycleMsg c{};
  c.cycle = 4242;
  c.vehicle_state = 1;
  c.mode = 3;
  c.imu_status = 2;
  // Roll 30 deg, then nothing else: tilt 30 deg.
  c.attitude_wxyz[0] = static_cast<float>(std::cos(15.0 * kPi / 180.0));
  c.attitude_wxyz[1] = static_cast<float>(std::sin(15.0 * kPi / 180.0));
  c.rate_rad_s[0] = static_cast<float>(kPi);  // 180 deg/s
  c.motor_command[0] = 0;
  c.motor_command[1] = 8191;
  c.motor_command[2] = 4096;
  c.motor_command[3] = 2048;
  c.esc_rpm[0] = 0;
  c.esc_rpm[1] = 40000;
  c.esc_rpm[2] = 20000;
  c.esc_rpm[3] = 10000;
  c.esc_stale_mask = 0b0100;
  c.battery_voltage_v = 15.25F;
  s.cycle = c;
  s.cycle_received_ns = s.now_ns - 50'000'000;
  qrecover::telemetry::HealthMsg h{};
  h.period_min_ns = 998'000;
  h.period_mean_ns = 1'000'000;
  h.period_max_ns = 1'004'000;
  h.lateness_p99_ns = 50'000;
  h.lateness_max_ns = 123'000;
  h.lateness_max_ns_run = 456'000;
  h.late_wakeups = 7;
  h.missed_periods = 2;
  h.can_tx_dropped = 3;
  h.imu_errors = 4;
  h.esc_stale_mask = 0b0100;
  h.esc_error_mask = 0b1000;
  h.ring_dropped_records = 9;
  h.ring_dropped_cycles = 8;
  h.ring_dropped_events = 1;
  s.health = h;
  s.health_received_ns = s.now_ns - 20'000'000;
  qrecover::telemetry::InfoMsg info{};
  std::strcpy(info.software_version, "0.1.0 (git abc1234)");
  std::strcpy(info.config_hash, "fnv1a64:0123456789abcdef");
  info.pid = 321;
  info.monotonic_ns = 0;
  info.realtime_ns = 1'700'000'000'000'000'000;  // 2023-11-14 22:13:20 UTC
  s.info = info;
  qrecover::telemetry::EventMsg e{};
  e.kind = 12;
  std::strcpy(e.kind_name, "mode_changed");
  e.mode_from = 2;
  e.mode_to = 3;
  std::strcpy(e.mode_cause_name, "guard_holds");
  std::strcpy(e.reason_name, "none");
  e.time_ns = 1'500'000'000;
  s.events.push_back(e);
  s.events_received = 1;
  return s;
}

TEST(DashboardRender, ShowsTheCyclesValuesInUnitsAPersonReads) {
  const auto lines = renderDashboard(flying(), 120);
  const std::string text = joined(lines);
  EXPECT_NE(text.find("vehicle ARMED"), std::string::npos) << text;
  EXPECT_NE(text.find("mode RECOVERY"), std::string::npos) << text;
  EXPECT_NE(text.find("cycle 4242"), std::string::npos) << text;
  EXPECT_NE(lineWith(lines, "attitude").find("roll   +30.0 deg"), std::string::npos) << text;
  EXPECT_NE(lineWith(lines, "attitude").find("tilt   30.0 deg"), std::string::npos) << text;
  EXPECT_NE(lineWith(lines, "rates").find("p   +180.0 deg/s"), std::string::npos) << text;
  EXPECT_NE(text.find("15.25 V"), std::string::npos) << text;
  EXPECT_NE(text.find("qrecoverd 0.1.0 (git abc1234) pid 321"), std::string::npos) << text;
  EXPECT_NE(text.find("config fnv1a64:0123456789abcdef  guard table none"), std::string::npos)
      << text;
  EXPECT_NE(text.find("period 998.0/1000.0/1004.0 us"), std::string::npos) << text;
  EXPECT_NE(text.find("lateness p99 < 50 us  max 123 us (run 456 us)"), std::string::npos) << text;
  EXPECT_NE(text.find("late 7  missed 2"), std::string::npos) << text;
  EXPECT_NE(text.find("CAN tx dropped 3  IMU errors 4"), std::string::npos) << text;
  EXPECT_NE(text.find("ESC stale --3-  errors ---4"), std::string::npos) << text;
  EXPECT_NE(text.find("ring drops 9 (cycles 8, events 1)"), std::string::npos) << text;
  EXPECT_NE(lineWith(lines, "  3  [").find("STALE"), std::string::npos) << text;
  EXPECT_EQ(lineWith(lines, "  1  [").find("STALE"), std::string::npos) << text;
}

TEST(DashboardRender, EventsCarryTheirCauseNamesAndTheVehiclesWallTime) {
  const std::string events = lineWith(renderDashboard(flying(), 120), "mode_changed");
  EXPECT_NE(events.find("mode_changed IDLING -> RECOVERY (guard_holds)"), std::string::npos)
      << events;
  // 1.5 s after the monotonic origin the mapping pins at 22:13:20 UTC.
  EXPECT_NE(events.find("22:13:21.500 UTC"), std::string::npos) << events;
}

TEST(DashboardRender, BarsScaleWithTheCommandTheSpeedAndTheWidth) {
  EXPECT_EQ(bar(0.0, 10), "..........");
  EXPECT_EQ(bar(0.5, 10), "#####.....");
  EXPECT_EQ(bar(1.0, 10), "##########");
  EXPECT_EQ(bar(2.0, 4), "####");  // clamped
  EXPECT_EQ(bar(-1.0, 4), "....");
  EXPECT_EQ(bar(std::nan(""), 4), "....");

  for (const int width : {80, 120, 200}) {
    const auto lines = renderDashboard(flying(), width);
    const std::string idle = lineWith(lines, "  1  [");
    const std::string full = lineWith(lines, "  2  [");
    const std::string half = lineWith(lines, "  3  [");
    const std::string quarter = lineWith(lines, "  4  [");
    const std::size_t cells = count(full, '#') / 2;  // each motor line has two bars
    ASSERT_GT(cells, 0U) << full;
    EXPECT_EQ(count(idle, '#'), 0U) << idle;
    EXPECT_EQ(count(idle, '.'), 2 * cells) << idle;
    // Command and speed at the same share: the two bars of a line are equal.
    EXPECT_NEAR(static_cast<double>(count(half, '#')), static_cast<double>(cells), 2.0) << half;
    EXPECT_NEAR(static_cast<double>(count(quarter, '#')), static_cast<double>(cells) / 2.0, 2.0)
        << quarter;
    if (width == 200) {
      EXPECT_GT(cells, 60U) << "a wide terminal gets wide bars: " << full;
    }
  }
}

TEST(DashboardRender, NoLineIsWiderThanTheTerminal) {
  for (const int width : {20, 40, 60, 80, 132, 250}) {
    for (const std::string& line : renderDashboard(flying(), width)) {
      EXPECT_LE(line.size(), static_cast<std::size_t>(width)) << line;
    }
  }
}

TEST(DashboardRender, AtEightyColumnsOnlyTheBarsNarrow) {
  // An ssh session's default terminal: every field is still there, nothing is cut.
  const auto wide = renderDashboard(flying(), 250);
  const auto narrow = renderDashboard(flying(), 80);
  ASSERT_EQ(wide.size(), narrow.size());
  for (std::size_t i = 0; i < wide.size(); ++i) {
    EXPECT_LE(narrow[i].size(), 80U) << narrow[i];
    if (wide[i].find('[') == std::string::npos) {  // not a motor line
      EXPECT_EQ(narrow[i], wide[i]);
    }
  }
}

TEST(DashboardRender, ASilentStreamSaysForHowLong) {
  DashboardSnapshot s = flying();
  EXPECT_EQ(joined(renderDashboard(s, 120)).find("no data for"), std::string::npos);
  s.now_ns = s.cycle_received_ns + 3'400'000'000;
  const std::string text = joined(renderDashboard(s, 120));
  EXPECT_NE(text.find("state_lite: no data for 3.4 s"), std::string::npos) << text;
  EXPECT_NE(text.find("health no data for 3.4 s"), std::string::npos) << text;
}

TEST(DashboardRender, BeforeTheFirstSampleItSaysWhatItWaitsFor) {
  DashboardSnapshot s;
  s.source = "domain 7 on lo";
  const std::string text = joined(renderDashboard(s, 100));
  EXPECT_NE(text.find("domain 7 on lo"), std::string::npos) << text;
  EXPECT_NE(text.find("waiting for rt/qrecover/state_lite"), std::string::npos) << text;
  EXPECT_NE(text.find("no rt/qrecover/health yet"), std::string::npos) << text;
}

}  // namespace
