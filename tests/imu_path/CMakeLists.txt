# The IMU path end to end in process: plant, IMU model, register model, driver, calibration and
# estimator through the paper's wall hits (no I/O, deterministic).
qrecover_add_gtest(imu_path_test
  SOURCES WallHitEstimationTest.cpp
  LIBS qrecover_vehicle_emulator qrecover_spi qrecover_estimation
  LABELS unit)
target_compile_definitions(imu_path_test PRIVATE
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")
