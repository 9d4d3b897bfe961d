// SpidevBus::open() says which device and which step failed, and why. The host has no spidev:
// a missing path fails at open(), /dev/null (a character device, but no spidev) at the first
// spidev ioctl. The transfers themselves are tested against the CUSE device in the test VM
// (cuse_spidev_vm_test).
#include <gtest/gtest.h>

#include <string>

#include "spi/SpidevBus.hpp"

namespace {

using qrecover::spi::SpidevBus;

TEST(SpidevBusOpen, MissingDeviceNamesThePathAndTheCause) {
  std::string error;
  EXPECT_FALSE(SpidevBus::open("/dev/qrecover-no-such-spidev", 3, 1'000'000, &error).has_value());
  EXPECT_EQ(error, "spidev \"/dev/qrecover-no-such-spidev\": open: No such file or directory");
}

TEST(SpidevBusOpen, NotASpidevFailsAtTheModeIoctl) {
  std::string error;
  EXPECT_FALSE(SpidevBus::open("/dev/null", 3, 1'000'000, &error).has_value());
  EXPECT_EQ(error,
            "spidev \"/dev/null\": set SPI mode 3 (SPI_IOC_WR_MODE): Inappropriate ioctl for "
            "device");
}

TEST(SpidevBusOpen, RefusesBadSettingsBeforeAnySystemCall) {
  std::string error;
  EXPECT_FALSE(SpidevBus::open("/dev/null", 4, 1'000'000, &error).has_value());
  EXPECT_EQ(error, "spidev \"/dev/null\": SPI mode 4 is not one of 0, 1, 2, 3");
  EXPECT_FALSE(SpidevBus::open("/dev/null", -1, 1'000'000, &error).has_value());
  EXPECT_NE(error.find("SPI mode -1"), std::string::npos) << error;
  EXPECT_FALSE(SpidevBus::open("/dev/null", 0, 0, &error).has_value());
  EXPECT_EQ(error, "spidev \"/dev/null\": the SPI clock must be above 0 Hz");
  EXPECT_FALSE(SpidevBus::open("/dev/null", 0, 1'000'000).has_value());  // no error string asked
}

}  // namespace
