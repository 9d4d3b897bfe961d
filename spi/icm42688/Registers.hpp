#pragma once
// TDK InvenSense ICM-42688-P: the registers, bits, FIFO record layout and scales that qrecover
// uses (datasheet DS-000347, user bank 0). The one source of truth for the daemon's driver
// (spi/icm42688/Icm42688Driver) and the emulator's register model (tools/emulator/imu).
#include <cstddef>
#include <cstdint>

namespace qrecover::spi::icm42688 {

/// SPI: bit 7 of the first byte selects a read; the other 7 bits are the register address.
inline constexpr std::uint8_t kReadFlag = 0x80;
inline constexpr std::uint8_t kAddressMask = 0x7F;

/// Number of user register banks (REG_BANK_SEL 0..4).
inline constexpr std::size_t kBankCount = 5;
/// Registers per bank (7-bit addresses).
inline constexpr std::size_t kBankSize = 128;

namespace reg {  // user bank 0 addresses
inline constexpr std::uint8_t kDeviceConfig = 0x11;
inline constexpr std::uint8_t kIntConfig = 0x14;
inline constexpr std::uint8_t kFifoConfig = 0x16;
inline constexpr std::uint8_t kTempData1 = 0x1D;  ///< TEMP_DATA1..GYRO_DATA_Z0: 0x1D-0x2A
inline constexpr std::uint8_t kTempData0 = 0x1E;
inline constexpr std::uint8_t kAccelDataX1 = 0x1F;
inline constexpr std::uint8_t kGyroDataX1 = 0x25;
inline constexpr std::uint8_t kTmstFsyncH = 0x2B;
inline constexpr std::uint8_t kTmstFsyncL = 0x2C;
inline constexpr std::uint8_t kIntStatus = 0x2D;
inline constexpr std::uint8_t kFifoCountH = 0x2E;
inline constexpr std::uint8_t kFifoCountL = 0x2F;
inline constexpr std::uint8_t kFifoData = 0x30;
inline constexpr std::uint8_t kSignalPathReset = 0x4B;
inline constexpr std::uint8_t kIntfConfig0 = 0x4C;
inline constexpr std::uint8_t kPwrMgmt0 = 0x4E;
inline constexpr std::uint8_t kGyroConfig0 = 0x4F;
inline constexpr std::uint8_t kAccelConfig0 = 0x50;
inline constexpr std::uint8_t kGyroAccelConfig0 = 0x52;
inline constexpr std::uint8_t kFifoConfig1 = 0x5F;
inline constexpr std::uint8_t kFifoConfig2 = 0x60;  ///< FIFO watermark [7:0] (bytes)
inline constexpr std::uint8_t kFifoConfig3 = 0x61;  ///< FIFO watermark [11:8] in bits 3:0
inline constexpr std::uint8_t kIntSource0 = 0x65;
inline constexpr std::uint8_t kWhoAmI = 0x75;
inline constexpr std::uint8_t kRegBankSel = 0x76;  ///< present in every bank
}  // namespace reg

/// The WHO_AM_I value of an ICM-42688-P.
inline constexpr std::uint8_t kWhoAmIValue = 0x47;

namespace bit {
/// DEVICE_CONFIG bit 0: software reset; registers usable again after 1 ms (datasheet 14.1).
inline constexpr std::uint8_t kSoftResetConfig = 0x01;
/// INT_STATUS (clear on read).
inline constexpr std::uint8_t kResetDone = 0x10;  ///< bit 4: the reset sequence finished
inline constexpr std::uint8_t kDataRdy = 0x08;    ///< bit 3: new data in the data registers
inline constexpr std::uint8_t kFifoThs = 0x04;    ///< bit 2: FIFO count reached the watermark
inline constexpr std::uint8_t kFifoFull = 0x02;   ///< bit 1: FIFO full / overflowed
/// SIGNAL_PATH_RESET bit 1: flush the FIFO (self-clearing).
inline constexpr std::uint8_t kFifoFlush = 0x02;
/// FIFO_CONFIG bits 7:6 FIFO_MODE: 00 bypass, 01 stream-to-FIFO, 1x stop-on-full.
inline constexpr std::uint8_t kFifoModeMask = 0xC0;
inline constexpr std::uint8_t kFifoModeBypass = 0x00;
inline constexpr std::uint8_t kFifoModeStream = 0x40;
/// INTF_CONFIG0.
inline constexpr std::uint8_t kFifoCountRec = 0x40;      ///< bit 6: count in records, not bytes
inline constexpr std::uint8_t kFifoCountEndian = 0x20;   ///< bit 5: 1 = count big-endian
inline constexpr std::uint8_t kSensorDataEndian = 0x10;  ///< bit 4: 1 = data big-endian
inline constexpr std::uint8_t kUiSifsDisableI2c = 0x03;  ///< bits 1:0 = 11: I2C off (SPI only)
/// PWR_MGMT0: bits 3:2 gyro mode, bits 1:0 accel mode; 11 = low-noise, 00 = off.
inline constexpr std::uint8_t kGyroModeMask = 0x0C;
inline constexpr std::uint8_t kAccelModeMask = 0x03;
inline constexpr std::uint8_t kGyroAccelLowNoise = 0x0F;
/// GYRO_CONFIG0 / ACCEL_CONFIG0: bits 7:5 full scale, bits 3:0 ODR.
inline constexpr std::uint8_t kFsSelMask = 0xE0;
inline constexpr unsigned kFsSelShift = 5;
inline constexpr std::uint8_t kOdrMask = 0x0F;
/// FIFO_CONFIG1: which data go into the FIFO (accel + gyro + temp = packet 3).
inline constexpr std::uint8_t kFifoHiresEn = 0x10;
inline constexpr std::uint8_t kFifoTempEn = 0x04;
inline constexpr std::uint8_t kFifoGyroEn = 0x02;
inline constexpr std::uint8_t kFifoAccelEn = 0x01;
/// REG_BANK_SEL bits 2:0.
inline constexpr std::uint8_t kBankSelMask = 0x07;
}  // namespace bit

/// Reset values of the bank-0 registers the model and the driver care about (datasheet 14);
/// every other register resets to 0x00.
namespace reset_value {
inline constexpr std::uint8_t kIntfConfig0 = 0x30;   ///< count in bytes, count and data big-endian
inline constexpr std::uint8_t kGyroConfig0 = 0x06;   ///< +-2000 dps, 1 kHz
inline constexpr std::uint8_t kAccelConfig0 = 0x06;  ///< +-16 g, 1 kHz
inline constexpr std::uint8_t kGyroAccelConfig0 = 0x11;
inline constexpr std::uint8_t kIntSource0 = 0x10;  ///< RESET_DONE routed to INT1
}  // namespace reset_value

/// ODR codes (GYRO_CONFIG0 / ACCEL_CONFIG0 bits 3:0).
namespace odr {
inline constexpr std::uint8_t k8kHz = 0x03;
inline constexpr std::uint8_t k4kHz = 0x04;
inline constexpr std::uint8_t k2kHz = 0x05;
inline constexpr std::uint8_t k1kHz = 0x06;
}  // namespace odr

/// The sample rate an ODR code selects [Hz]; 0 for a reserved code. 12.5 Hz and below are
/// rounded down to whole hertz.
constexpr int odrHz(std::uint8_t code) noexcept {
  switch (code & bit::kOdrMask) {
    case 0x01:
      return 32000;
    case 0x02:
      return 16000;
    case 0x03:
      return 8000;
    case 0x04:
      return 4000;
    case 0x05:
      return 2000;
    case 0x06:
      return 1000;
    case 0x07:
      return 200;
    case 0x08:
      return 100;
    case 0x09:
      return 50;
    case 0x0A:
      return 25;
    case 0x0B:
      return 12;
    case 0x0F:
      return 500;
    default:
      return 0;
  }
}

/// The ODR code of a sample rate qrecover supports (1, 2, 4, 8 kHz); 0 for any other rate.
constexpr std::uint8_t odrCode(int rate_hz) noexcept {
  switch (rate_hz) {
    case 1000:
      return odr::k1kHz;
    case 2000:
      return odr::k2kHz;
    case 4000:
      return odr::k4kHz;
    case 8000:
      return odr::k8kHz;
    default:
      return 0;
  }
}

/// Full-scale codes (bits 7:5 of GYRO_CONFIG0 / ACCEL_CONFIG0, before the shift).
namespace fs {
inline constexpr std::uint8_t kGyro2000Dps = 0;
inline constexpr std::uint8_t kGyro1000Dps = 1;
inline constexpr std::uint8_t kGyro500Dps = 2;
inline constexpr std::uint8_t kGyro250Dps = 3;
inline constexpr std::uint8_t kAccel16G = 0;
inline constexpr std::uint8_t kAccel8G = 1;
inline constexpr std::uint8_t kAccel4G = 2;
inline constexpr std::uint8_t kAccel2G = 3;
}  // namespace fs

/// Gyro sensitivity of a GYRO_FS_SEL code [LSB/(deg/s)]: 16.4 at +-2000 dps, doubling with each
/// halving of the range (datasheet table 1).
constexpr double gyroLsbPerDps(std::uint8_t fs_sel) noexcept {
  double lsb = 16.4;
  for (unsigned i = 0; i < (fs_sel & 0x07U); ++i) {
    lsb *= 2.0;
  }
  return lsb;
}

/// Accelerometer sensitivity of an ACCEL_FS_SEL code [LSB/g]: 2048 at +-16 g (datasheet
/// table 2); codes above 3 are reserved and treated as +-2 g.
constexpr double accelLsbPerG(std::uint8_t fs_sel) noexcept {
  const unsigned code = fs_sel & 0x07U;
  return 2048.0 * static_cast<double>(1U << (code > 3U ? 3U : code));
}

/// Standard gravity [m/s^2], the g of the accelerometer's sensitivity.
inline constexpr double kStandardGravity = 9.80665;
/// FIFO temperature: degC = value / 2.07 + 25 (8-bit FIFO field).
inline constexpr double kFifoTempLsbPerDegC = 2.07;
/// Register temperature (TEMP_DATA1/0): degC = value / 132.48 + 25.
inline constexpr double kRegisterTempLsbPerDegC = 132.48;
inline constexpr double kTempOffsetDegC = 25.0;

/// FIFO size [bytes].
inline constexpr std::size_t kFifoSizeBytes = 2048;
/// Packet 3: header, accel xyz, gyro xyz, temperature, timestamp [bytes].
inline constexpr std::size_t kPacket3Bytes = 16;
/// Packet-3 records that fit the FIFO.
inline constexpr std::size_t kFifoCapacityPackets = kFifoSizeBytes / kPacket3Bytes;

/// FIFO header bits.
namespace header {
inline constexpr std::uint8_t kMsg = 0x80;           ///< bit 7: FIFO empty
inline constexpr std::uint8_t kAccel = 0x40;         ///< bit 6: accel data present
inline constexpr std::uint8_t kGyro = 0x20;          ///< bit 5: gyro data present
inline constexpr std::uint8_t k20 = 0x10;            ///< bit 4: 20-bit (hi-res) data
inline constexpr std::uint8_t kTimestampOdr = 0x08;  ///< bits 3:2 = 10: ODR timestamp
/// The header of a packet-3 record as the chip writes it (accel + gyro + ODR timestamp).
inline constexpr std::uint8_t kPacket3 = kAccel | kGyro | kTimestampOdr;
/// A packet 3 is valid when (header & kPacket3Mask) == kPacket3 (bits 2:0 are FSYNC and ODR
/// change flags).
inline constexpr std::uint8_t kPacket3Mask = 0xF8;
}  // namespace header

/// The value that marks an invalid sample in the FIFO (and the data registers).
inline constexpr std::int16_t kInvalidSample = -32768;
/// The largest magnitude a valid sample takes; a sensor at the end of its range reads it.
inline constexpr std::int16_t kFullScaleRaw = 32767;

}  // namespace qrecover::spi::icm42688
