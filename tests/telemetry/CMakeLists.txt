# telemetry/: the DDS publisher in process (unit), and qrecoverd's topics received by a plain
# Cyclone DDS subscriber over the loopback interface while the daemon flies qrecover-emu (vcan).

# The independent subscriber: the generated C types and Cyclone only.
add_executable(telemetry_listener telemetry_listener.cpp)
qrecover_target_defaults(telemetry_listener)
target_link_libraries(telemetry_listener PRIVATE qrecover_msgs)

qrecover_add_gtest(telemetry_test
  SOURCES cycle_fields_test.cpp cycle_formats_test.cpp dds_publisher_test.cpp dds_start_test.cpp
          dds_telemetry_test.cpp loop_health_test.cpp
  LIBS qrecover_telemetry qrecover_realtime qrecover_records qrecover_cycle_fields_doc
  LABELS unit)
target_compile_definitions(telemetry_test PRIVATE QRECOVER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

qrecover_add_gtest(telemetry_vcan_test
  SOURCES daemon_dds_test.cpp
  LIBS qrecover_test_support
  LABELS vcan)
target_compile_definitions(telemetry_vcan_test PRIVATE
  QRECOVERD_PATH="$<TARGET_FILE:qrecoverd>"
  QRECOVERCTL_PATH="$<TARGET_FILE:qrecoverctl>"
  QRECOVER_EMU_PATH="$<TARGET_FILE:qrecover-emu>"
  TELEMETRY_LISTENER_PATH="$<TARGET_FILE:telemetry_listener>"
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")
add_dependencies(telemetry_vcan_test qrecoverd qrecoverctl qrecover-emu telemetry_listener)
