# Tests of the loop core (daemon/core/): deterministic, on the host, against the in-process CAN
# bus and fake ESC nodes.
qrecover_add_gtest(loop_core_test
  SOURCES CanMonitorTest.cpp LoopBusTest.cpp LoopCoreTest.cpp LoopImuTest.cpp LoopPartsTest.cpp
          LoopResumeTest.cpp
          LoopStageObserverTest.cpp
          VehicleStateMachineTest.cpp
  LIBS qrecover_loop_core qrecover_esc_link_config qrecover_can_memory qrecover_emu_imu
       qrecover_alloc_counter
  LABELS unit)

# Its own binary: it replaces the global operator new/delete and malloc/free.
qrecover_add_gtest(loop_core_alloc_test
  SOURCES loop_core_alloc_test.cpp
  LIBS qrecover_loop_core qrecover_esc_link_config qrecover_can_memory qrecover_emu_imu
       qrecover_alloc_counter
  LABELS unit)
