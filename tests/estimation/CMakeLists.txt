# Tests of estimation/: the attitude estimator, the gyro bias calibrator and the IMU mounting,
# against synthetic samples of known motion, on the host.
qrecover_add_gtest(estimation_test
  SOURCES AttitudeEstimatorTest.cpp DragAidedTiltTest.cpp GyroBiasCalibratorTest.cpp
    HoverThrustEstimatorTest.cpp
    ImuMountingTest.cpp
  LIBS qrecover_estimation
  LABELS unit)

# Its own binary: it replaces the global operator new/delete and malloc/free.
qrecover_add_gtest(estimation_alloc_test
  SOURCES estimation_alloc_test.cpp
  LIBS qrecover_estimation qrecover_alloc_counter
  LABELS unit)

# The collision detector: synthetic signals, and the plant's wall hits and no-collision runs
# (tools/plant/, test-only).
qrecover_add_gtest(collision_detector_test
  SOURCES CollisionDetectorTest.cpp CollisionDetectorScenarioTest.cpp
  LIBS qrecover_estimation qrecover_plant
  LABELS unit)
target_compile_definitions(collision_detector_test
  PRIVATE QRECOVER_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")
# Its own binary: it replaces the global operator new/delete and malloc/free.
qrecover_add_gtest(collision_detector_alloc_test
  SOURCES CollisionDetectorAllocTest.cpp
  LIBS qrecover_estimation qrecover_alloc_counter
  LABELS unit)
