// qrecoverd --record: one CSV line per CycleRecord, with as many cells as the header names, in
// the header's order; events are not lines.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/shell/CycleCsvRecorder.hpp"

namespace qrecover::daemon {
namespace {

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) {
    out.push_back(cell);
  }
  return out;
}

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

  const std::vector<std::string> header = cells(kCycleCsvHeader);
  const std::vector<std::string> line = cells(cycleCsvLine(r));
  ASSERT_EQ(line.size(), header.size());
  auto at = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) {
        return line[i];
      }
    }
    ADD_FAILURE() << "no column " << name;
    return std::string();
  };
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
  char buffer[1024];
  int lines = 0;
  while (std::fgets(buffer, sizeof buffer, file) != nullptr) {
    ++lines;
  }
  std::fclose(file);
  EXPECT_EQ(lines, 3);
}

}  // namespace
}  // namespace qrecover::daemon
