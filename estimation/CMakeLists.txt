# estimation/: attitude estimation and IMU calibration, pure (no I/O, clocks
# or allocation in step functions). The collision detector joins later.
add_library(qrecover_estimation STATIC
  AttitudeEstimator.cpp
  CollisionDetector.cpp
  GyroBiasCalibrator.cpp
  HoverThrustEstimator.cpp
  ImuMounting.cpp
  RotorDragObserver.cpp)
qrecover_target_defaults(qrecover_estimation)
target_link_libraries(qrecover_estimation PUBLIC Eigen3::Eigen)
