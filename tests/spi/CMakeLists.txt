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
