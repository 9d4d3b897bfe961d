# --- ICM-42688-P driver and register model (owner: icm) -------------------------------------
# The driver against the register model, in-process: bring-up, FIFO parsing, clock beat, faults.
qrecover_add_gtest(icm42688_test
  SOURCES Icm42688ModelTest.cpp Icm42688DriverTest.cpp
  LIBS qrecover_spi qrecover_emu_imu
  LABELS unit)

# Its own binary: it replaces the global operator new/delete and malloc/free.
qrecover_add_gtest(icm42688_alloc_test
  SOURCES icm42688_alloc_test.cpp
  LIBS qrecover_spi qrecover_emu_imu qrecover_alloc_counter
  LABELS unit)
# --- end ICM-42688-P ---------------------------------------------------------------------------

# --- SpidevBus and CuseSpidev (owner: cuse) ------------------------------------------------
# SpidevBus::open() errors on the host (no spidev here): a missing device, a device that is no
# spidev (/dev/null).
qrecover_add_gtest(spidev_open_test
  SOURCES spidev_open_test.cpp
  LIBS qrecover_spidev
  LABELS unit)

# The emulator's CUSE spidev device driven by SpidevBus, the daemon's backend: needs root and
# /dev/cuse, so it runs in the test VM.
qrecover_add_gtest(cuse_spidev_vm_test
  SOURCES cuse_spidev_vm_test.cpp
  LIBS qrecover_emu_cuse qrecover_spidev Threads::Threads
  LABELS vcan)

# CuseSpidev::start() errors on the host: invalid or taken names, no /dev/cuse, no root.
qrecover_add_gtest(cuse_spidev_start_test
  SOURCES cuse_spidev_start_test.cpp
  LIBS qrecover_emu_cuse
  LABELS unit)

# SpidevBus::transfer() allocates nothing (on the CUSE device, in the test VM). Its own binary: it
# replaces the global allocation functions.
qrecover_add_gtest(cuse_spidev_alloc_vm_test
  SOURCES cuse_spidev_alloc_vm_test.cpp
  LIBS qrecover_emu_cuse qrecover_spidev qrecover_alloc_counter
  LABELS vcan)
# --- end SpidevBus and CuseSpidev -------------------------------------------------------------
