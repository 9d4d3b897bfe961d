# The emulated IMU: the ICM-42688-P register model (pure, a spi::SpiBus itself).
add_library(qrecover_emu_imu STATIC Icm42688Model.cpp)
qrecover_target_defaults(qrecover_emu_imu)
target_link_libraries(qrecover_emu_imu PUBLIC qrecover_spi)

# --- CuseSpidev (owner: cuse) --------------------------------------------------------------
# CuseSpidev: any spi::SpiBus served as a real spidev character device through CUSE (needs root
# and /dev/cuse at run time), and LockedSpiBus.
pkg_check_modules(FUSE3 REQUIRED IMPORTED_TARGET fuse3)
add_library(qrecover_emu_cuse STATIC CuseSpidev.cpp)
qrecover_target_defaults(qrecover_emu_cuse)
target_link_libraries(qrecover_emu_cuse PRIVATE PkgConfig::FUSE3 Threads::Threads)
# --- end CuseSpidev ---------------------------------------------------------------------------
