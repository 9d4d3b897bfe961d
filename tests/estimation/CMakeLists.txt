# Tests of estimation/: the attitude estimator, the gyro bias calibrator and the IMU mounting,
# against synthetic samples of known motion, on the host.
qrecover_add_gtest(estimation_test
  SOURCES AttitudeEstimatorTest.cpp GyroBiasCalibratorTest.cpp ImuMountingTest.cpp
  LIBS qrecover_estimation
  LABELS unit)

# Its own binary: it replaces the global operator new/delete and malloc/free.
qrecover_add_gtest(estimation_alloc_test
  SOURCES estimation_alloc_test.cpp
  LIBS qrecover_estimation qrecover_alloc_counter
  LABELS unit)
