# qrecover-recorder: its files without DDS (unit), and the program itself over Cyclone DDS on
# the loopback interface with the project's publisher (host: Cyclone runs on lo without the VM).
qrecover_add_gtest(flight_recorder_test
  SOURCES FlightRecorderTest.cpp WriterTrustTest.cpp
  LIBS qrecover_recorder qrecover_test_support
  LABELS unit)

qrecover_add_gtest(recorder_dds_test
  SOURCES recorder_dds_test.cpp
  LIBS qrecover_recorder qrecover_replay qrecover_telemetry qrecover_test_support
  LABELS unit)
target_compile_definitions(recorder_dds_test PRIVATE
  QRECOVER_RECORDER_PATH="$<TARGET_FILE:qrecover-recorder>")
add_dependencies(recorder_dds_test qrecover-recorder)
