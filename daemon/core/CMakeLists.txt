# daemon/core/: the loop core, one step() per cycle over small interfaces (clock, command ring,
# ESC link, output sink). No I/O of its own: the real-time shell, the tests and the Monte Carlo
# tool each give it their own backends.
add_library(qrecover_loop_core STATIC
  CanMonitor.cpp
  EscMonitor.cpp
  ImuPipeline.cpp
  ImuSampleStage.cpp
  LoopCore.cpp
  RecoveryGuard.cpp
  SetpointStream.cpp
  VehicleStateMachine.cpp)
qrecover_target_defaults(qrecover_loop_core)
# qrecover_config only for loopCoreConfigFrom; step() touches none of it.
target_link_libraries(qrecover_loop_core PUBLIC
  qrecover_records qrecover_esc_link qrecover_spi qrecover_estimation qrecover_control
  qrecover_control_from_config qrecover_config
  Eigen3::Eigen)
