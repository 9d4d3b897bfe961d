# The ESC link (can/esc/) and the emulated ESCs (tools/emulator/) against the in-process bus:
# deterministic, on the host.
qrecover_add_gtest(esc_link_test
  SOURCES EscLinkTest.cpp
  LIBS qrecover_esc_link qrecover_can_memory
  LABELS unit)

qrecover_add_gtest(emulated_esc_test
  SOURCES EmulatedEscTest.cpp EmuOptionsTest.cpp
  LIBS qrecover_emulator qrecover_esc_link qrecover_can_memory
  LABELS unit)

# The qrecover-emu command line, run as a user would: exit status and message.
set(expect ${CMAKE_SOURCE_DIR}/tests/support/expect-run)
set(shipped_config ${CMAKE_SOURCE_DIR}/config/qrecoverd.toml)
add_test(NAME qrecover_emu_help
  COMMAND ${expect} 0 "usage: qrecover-emu --config FILE" $<TARGET_FILE:qrecover-emu> --help)
add_test(NAME qrecover_emu_requires_config
  COMMAND ${expect} 2 "--config is required" $<TARGET_FILE:qrecover-emu>)
add_test(NAME qrecover_emu_rejects_unknown_arguments
  COMMAND ${expect} 2 "not expected: --frobnicate"
          $<TARGET_FILE:qrecover-emu> --config ${shipped_config} --frobnicate)
add_test(NAME qrecover_emu_rejects_a_bad_duration
  COMMAND ${expect} 2 "--duration: -1 is not a number"
          $<TARGET_FILE:qrecover-emu> --config ${shipped_config} --duration -1)
add_test(NAME qrecover_emu_rejects_a_missing_config
  COMMAND ${expect} 1 "no_such_file.toml: cannot open"
          $<TARGET_FILE:qrecover-emu> --config ${CMAKE_CURRENT_SOURCE_DIR}/no_such_file.toml)
add_test(NAME qrecover_emu_fails_without_the_interface
  COMMAND ${expect} 1 "qrecover-emu: .*qrnosuchcan0"
          $<TARGET_FILE:qrecover-emu> --config ${shipped_config} --interface qrnosuchcan0)
set_tests_properties(qrecover_emu_help qrecover_emu_requires_config
  qrecover_emu_rejects_unknown_arguments qrecover_emu_rejects_a_bad_duration
  qrecover_emu_rejects_a_missing_config qrecover_emu_fails_without_the_interface
  PROPERTIES LABELS unit)

# A bad scenario is refused with file:line:column, the key and the allowed range, before any I/O.
add_test(NAME qrecover_emu_rejects_a_bad_scenario
  COMMAND ${expect} 1 "bad_restitution.toml:5:5: physics.e = 1.4 is out of range"
          $<TARGET_FILE:qrecover-emu> --config ${shipped_config}
          --scenario ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_restitution.toml)
set_tests_properties(qrecover_emu_rejects_a_bad_scenario PROPERTIES LABELS unit)

qrecover_add_gtest(vehicle_emulator_test
  SOURCES VehicleEmulatorTest.cpp FaultInjectorTest.cpp
  LIBS qrecover_vehicle_emulator qrecover_can_memory
  LABELS unit)
