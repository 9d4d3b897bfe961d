# Tests of control/ on the host: the attitude controller on the kinematics, the allocation and the
# motor model, the closed loop over 10,000 attitudes, and the allocation-free proof.
qrecover_add_gtest(control_test
  SOURCES AttitudeControllerTest.cpp ClosedLoopTest.cpp FlightModesTest.cpp GuardTableTest.cpp
    RecoveryAxisModelTest.cpp ThrustAllocationTest.cpp
  LIBS qrecover_control
  LABELS unit)

# Its own binary: it replaces the global operator new/delete and malloc/free.
qrecover_add_gtest(control_alloc_test
  SOURCES control_alloc_test.cpp
  LIBS qrecover_control qrecover_alloc_counter
  LABELS unit)
