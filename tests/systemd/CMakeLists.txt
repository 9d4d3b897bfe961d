# The systemd units: `systemd-analyze verify` clean and an exposure of at most 2.0 in
# `systemd-analyze security --offline=yes`, on the host (no running systemd needed).
add_test(NAME systemd_units_verify_and_security
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-units ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}/systemd)
set_tests_properties(systemd_units_verify_and_security PROPERTIES LABELS unit)
