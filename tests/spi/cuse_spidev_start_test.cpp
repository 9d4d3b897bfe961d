// CuseSpidev::start() refuses what it can check before creating anything, and says what is
// missing where there is no CUSE (the host: no /dev/cuse, or no root). The device itself is tested
// in the test VM (cuse_spidev_vm_test).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <span>
#include <string>

#include "tools/emulator/imu/CuseSpidev.hpp"

namespace {

using qrecover::emu::CuseSpidev;

class NeverCalled final : public qrecover::spi::SpiBus {
 public:
  bool transfer(std::span<const std::uint8_t>, std::span<std::uint8_t>) noexcept override {
    ++calls;
    return false;
  }
  int calls = 0;
};

TEST(CuseSpidevStart, RefusesInvalidNames) {
  NeverCalled bus;
  for (const std::string& name :
       {std::string(), std::string("spi/dev"), std::string("spidev 0"), std::string(65, 'a')}) {
    std::string error;
    EXPECT_EQ(CuseSpidev::start(name, bus, &error), nullptr) << name;
    EXPECT_EQ(error, "CUSE spidev \"/dev/" + name +
                         "\": a device name has 1 to 64 characters of A-Z a-z 0-9 . _ -");
  }
  EXPECT_EQ(bus.calls, 0);
}

TEST(CuseSpidevStart, RefusesANameThatExists) {
  NeverCalled bus;
  std::string error;
  EXPECT_EQ(CuseSpidev::start("null", bus, &error), nullptr);
  EXPECT_EQ(error,
            "CUSE spidev \"/dev/null\": the node already exists (another device of that name)");
}

TEST(CuseSpidevStart, SaysWhatIsMissingWithoutCuse) {
  NeverCalled bus;
  std::string error;
  const std::string name = "spidev-qrecover-host-" + std::to_string(::getpid());
  const auto device = CuseSpidev::start(name, bus, &error);
  if (::access("/dev/cuse", F_OK) != 0) {
    EXPECT_EQ(device, nullptr);
    EXPECT_EQ(error, "CUSE spidev \"/dev/" + name +
                         "\": /dev/cuse not found: load the cuse module (modprobe cuse); the test "
                         "VM does this");
  } else if (::geteuid() != 0) {
    EXPECT_EQ(device, nullptr);
    EXPECT_NE(error.find("a CUSE device needs root"), std::string::npos) << error;
  } else {  // a machine with CUSE, as root: the device comes up
    ASSERT_NE(device, nullptr) << error;
    EXPECT_EQ(::access(device->devicePath().c_str(), F_OK), 0);
  }
}

}  // namespace
