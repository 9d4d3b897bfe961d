# Tests of control/ on the host: the attitude controller on the kinematics, the allocation and the
# motor model, the closed loop over 10,000 attitudes, and the allocation-free proof.
qrecover_add_gtest(control_test
  SOURCES AttitudeControllerTest.cpp ClosedLoopTest.cpp
  LIBS qrecover_control
  LABELS unit)
