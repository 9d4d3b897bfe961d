# The emulated IMU: the ICM-42688-P register model (pure, a spi::SpiBus itself).
add_library(qrecover_emu_imu STATIC Icm42688Model.cpp)
qrecover_target_defaults(qrecover_emu_imu)
target_link_libraries(qrecover_emu_imu PUBLIC qrecover_spi)
