# control/: attitude and rate control, collective thrust, allocation and the motor model (issue
# 5), the hybrid mode automaton (FlightModes), pure (no I/O, clocks or allocation in step
# functions).
add_library(qrecover_control STATIC
  AttitudeController.cpp
  AttitudeThrustController.cpp
  CollectiveThrust.cpp
  FlightModes.cpp
  GuardTable.cpp
  MotorModel.cpp
  RateController.cpp
  ThrustAllocation.cpp)
qrecover_target_defaults(qrecover_control)
target_link_libraries(qrecover_control PUBLIC Eigen3::Eigen)
add_subdirectory(from_config)
