// qrecoverd --record: one CSV line per CycleRecord, with as many cells as the header names, in
// the header's order; events are not lines.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "records/CycleCsvRecorder.hpp"
#include "tests/support/CsvTable.hpp"

namespace qrecover::daemon {
namespace {

using testing::CsvTable;

TEST(CycleCsvRecorder, OneLinePerCycleWithTheHeadersColumns) {
  CycleRecord r;
  r.time_ns = 123'456'789'012;
  r.cycle = 42;
  r.state = VehicleState::kArmed;
  r.imu_status = ImuStatus::kReady;
  r.imu_samples = 2;
  r.imu_samples_total = 9001;
  r.imu_samples_lost = 16;
  r.attitude_wxyz = {0.5F, 0.5F, -0.5F, 0.5F};
  r.command = {491, 492, 493, 494};
  r.esc_rpm = {1800, 1801, 1802, -1};
  r.missed_periods = 3;

  // A line with fewer or more cells than the header is no row of the table.
  const CsvTable table =
      CsvTable::fromText(std::string(kCycleCsvHeader) + "\n" + cycleCsvLine(r) + "\n");
  ASSERT_EQ(table.rows(), 1U);
  auto at = [&](const std::string& name) { return table.text(0, table.column(name)); };
  EXPECT_EQ(at("time_ns"), "123456789012");
  EXPECT_EQ(at("cycle"), "42");
  EXPECT_EQ(at("state"), "ARMED");
  EXPECT_EQ(at("imu_status"), "ready");
  EXPECT_EQ(at("imu_samples"), "2");
  EXPECT_EQ(at("imu_samples_total"), "9001");
  EXPECT_EQ(at("imu_samples_lost"), "16");
  EXPECT_EQ(std::stod(at("qz")), 0.5);
  EXPECT_EQ(std::stod(at("qy")), -0.5);
  EXPECT_EQ(at("cmd4"), "494");
  EXPECT_EQ(at("rpm4"), "-1");
  EXPECT_EQ(at("missed_periods"), "3");

  // Through a file: the header, then cycles only.
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  CycleCsvRecorder recorder(file);
  recorder.consume(Record::of(r));
  recorder.consume(Record::of(EventRecord{.kind = EventKind::kImuFault}));
  recorder.consume(Record::of(r));
  EXPECT_EQ(recorder.lines(), 2U);
  std::rewind(file);
  int lines = 0;
  for (int c = std::fgetc(file); c != EOF; c = std::fgetc(file)) {
    lines += c == '\n' ? 1 : 0;
  }
  std::fclose(file);
  EXPECT_EQ(lines, 3);
}

}  // namespace
}  // namespace qrecover::daemon

namespace qrecover::daemon {
namespace {

// What qrecover-replay reads back: every field of the record, floats bit for bit (the exact
// columns), the inputs (raw samples, commands, ESC feedback) included; and an error naming the
// column for a bad cell.
TEST(CycleCsvReader, EveryFieldReadsBackAsWritten) {
  CycleRecord r;
  r.time_ns = 987'654'321'000;
  r.cycle = 77;
  r.state = VehicleState::kFailsafe;
  r.mode = control::FlightMode::kIdling;
  r.imu_status = ImuStatus::kLost;
  r.attitude_wxyz = {0.123456789F, -0.3F, 1e-9F, 0.7071068F};
  r.rate_rad_s = {12.3456789F, -0.000123F, 3.0F};
  r.torque_setpoint_n_m = {1.5e-4F, -2.25e-3F, 7.0F};
  r.guard_value = -0.0625F;
  r.collision_strong = true;
  r.imu_driver_running = true;
  r.imu_samples = 3;
  r.imu_raw[2] = {.time_offset_ns = -1'999'999, .accel = {-32768, 32767, 5}, .gyro = {-1, 0, 1}};
  r.commands_taken = 2;
  r.commands[1] = {.kind = CommandKind::kSetpoint,
                   .request_id = 4'000'000'000U,
                   .attitude_wxyz = {0.99F, 0.01F, -0.02F, 0.1F},
                   .collective_thrust = 0.0776F};
  r.esc[3] = {.status_offset_ns = EscFeedback::kStatusNever,
              .voltage_v = 15.8125F,
              .error_count = 12,
              .reboots = 2};
  r.foreign_raw_commands = 3;
  r.foreign_raw_command_offset_ns = -42;

  CycleCsvReader reader;
  ASSERT_EQ(reader.setHeader(kCycleCsvHeader), "");
  CycleRecord back;
  ASSERT_EQ(reader.parse(cycleCsvLine(r), back), "");
  EXPECT_EQ(cycleCsvLine(back), cycleCsvLine(r));
  EXPECT_EQ(back.attitude_wxyz, r.attitude_wxyz);
  EXPECT_EQ(back.rate_rad_s, r.rate_rad_s);
  EXPECT_EQ(back.torque_setpoint_n_m, r.torque_setpoint_n_m);
  EXPECT_EQ(back.state, VehicleState::kFailsafe);
  EXPECT_EQ(back.mode, control::FlightMode::kIdling);
  EXPECT_EQ(back.imu_raw[2].accel, r.imu_raw[2].accel);
  EXPECT_EQ(back.imu_raw[2].time_offset_ns, -1'999'999);
  EXPECT_EQ(back.commands[1].kind, CommandKind::kSetpoint);
  EXPECT_EQ(back.commands[1].request_id, 4'000'000'000U);
  EXPECT_EQ(back.commands[1].attitude_wxyz, r.commands[1].attitude_wxyz);
  EXPECT_EQ(back.esc[3].status_offset_ns, EscFeedback::kStatusNever);
  EXPECT_EQ(back.esc[3].voltage_v, 15.8125F);
  EXPECT_EQ(back.foreign_raw_command_offset_ns, -42);

  std::string line = cycleCsvLine(r);
  line.replace(line.find(",FAILSAFE,"), 10, ",FLYING,");
  EXPECT_EQ(reader.parse(line, back), "column state: 'FLYING' is not a valid value");
  EXPECT_EQ(reader.setHeader("time_ns,cycle"), "the header has no column state");
}

}  // namespace
}  // namespace qrecover::daemon
