# The systemd units: `systemd-analyze verify` clean and an exposure of at most 2.0 in
# `systemd-analyze security --offline=yes`, on the host (no running systemd needed).
add_test(NAME systemd_units_verify_and_security
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-units ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}/systemd)
set_tests_properties(systemd_units_verify_and_security PROPERTIES LABELS unit)

# qrecoverd.service under a real systemd in the test VM (tools/vm-run --systemd; tools/test runs
# the `systemd` label there): READY, stop, kill -9, the watchdog, the in-flight resume. It installs
# the build (cmake --install --prefix /usr) into the VM's throw-away overlay, never on the host.
qrecover_add_gtest(service_systemd_test
  SOURCES service_test.cpp
  LIBS qrecover_dronecan qrecover_test_support
  LABELS systemd)
target_compile_definitions(service_systemd_test PRIVATE
  QRECOVER_BUILD_DIR="${CMAKE_BINARY_DIR}"
  QRECOVER_EMU_PATH="$<TARGET_FILE:qrecover-emu>")
add_dependencies(service_systemd_test qrecoverd qrecoverctl qrecover-emu qrecover-esc)
qrecover_test_uses_hooks(service_systemd_test)
