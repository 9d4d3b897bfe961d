# The qrecoverd command line, run as a user would: exit status and message. In the arm64 cross
# build the daemon runs under qemu-user (the emulator is empty natively), and the command-line
# checks are among the tests run there (label arm64): the packaged binary reads the shipped
# config. The two starts below are not: under qemu-user the daemon's start does not return.
set(expect ${CMAKE_SOURCE_DIR}/tests/support/expect-run)
set(qrecoverd ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:qrecoverd>)
add_test(NAME qrecoverd_check_config_accepts_shipped
  COMMAND ${expect} 0 "qrecoverd.toml: valid"
          ${qrecoverd} --check-config ${CMAKE_SOURCE_DIR}/config/qrecoverd.toml)
add_test(NAME qrecoverd_check_config_rejects_out_of_range
  COMMAND ${expect} 1 "out_of_range.toml:3:[0-9]+: loop.priority = 120 is out of range: allowed 1..99"
          ${qrecoverd} --check-config ${CMAKE_CURRENT_SOURCE_DIR}/data/out_of_range.toml)
add_test(NAME qrecoverd_check_config_rejects_missing_file
  COMMAND ${expect} 1 "no_such_file.toml: cannot open"
          ${qrecoverd} --check-config ${CMAKE_CURRENT_SOURCE_DIR}/data/no_such_file.toml)
add_test(NAME qrecoverd_rejects_unknown_arguments
  COMMAND ${expect} 2 "usage: qrecoverd" ${qrecoverd} --frobnicate)
# --check-config loads the guard table as the daemon does at start (daemon::loadStartGuard), and
# reads only a regular file: a FIFO or a device never blocks it.
set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME qrecoverd_check_config_rejects_a_mismatched_guard_table
  COMMAND ${expect} 1 "guard_mismatch.toml: reachability.guard_table = .*computed for recovery.attitude_gain = 16, the running config has recovery.attitude_gain = 9"
          ${qrecoverd} --check-config ${data}/guard_mismatch.toml)
add_test(NAME qrecoverd_check_config_rejects_a_missing_guard_table
  COMMAND ${expect} 1 "guard table .*no_such_table.qrt: cannot open: No such file or directory"
          ${qrecoverd} --check-config ${data}/guard_missing.toml)
add_test(NAME qrecoverd_check_config_rejects_a_file_that_is_no_guard_table
  COMMAND ${expect} 1 "guard table /etc/passwd: (shorter than a header|not a guard table)"
          ${qrecoverd} --check-config ${data}/guard_not_a_table.toml)
add_test(NAME qrecoverd_check_config_needs_no_table_for_the_baseline
  COMMAND ${expect} 0 "baseline_without_table.toml: valid"
          ${qrecoverd} --check-config ${data}/baseline_without_table.toml)
add_test(NAME qrecoverd_check_config_refuses_a_character_device
  COMMAND ${expect} 1 "/dev/zero: cannot read: is a character device, not a regular file"
          ${qrecoverd} --check-config /dev/zero)
add_test(NAME qrecoverd_check_config_refuses_a_fifo_without_blocking
  COMMAND ${expect} 1 "cannot read: is a FIFO, not a regular file"
          sh -c "d=$(mktemp -d) && mkfifo $d/fifo.toml && ${qrecoverd} --check-config $d/fifo.toml; s=$?; rm -rf $d; exit $s")
set_tests_properties(qrecoverd_check_config_refuses_a_fifo_without_blocking PROPERTIES TIMEOUT 20)
set_tests_properties(qrecoverd_check_config_rejects_a_mismatched_guard_table
  qrecoverd_check_config_rejects_a_missing_guard_table
  qrecoverd_check_config_rejects_a_file_that_is_no_guard_table
  qrecoverd_check_config_needs_no_table_for_the_baseline
  qrecoverd_check_config_refuses_a_character_device
  qrecoverd_check_config_refuses_a_fifo_without_blocking PROPERTIES LABELS "unit")

# The flight binary has no test hooks: their options are unknown to it (qrecoverd-test-hooks).
add_test(NAME qrecoverd_has_no_test_hooks
  COMMAND ${expect} 2 "unknown option or bad value: --test-only-stall-at-cycle 5"
          ${qrecoverd} --test-only-stall-at-cycle 5 --config ${CMAKE_SOURCE_DIR}/config/qrecoverd.toml)
set_tests_properties(qrecoverd_check_config_accepts_shipped
  qrecoverd_check_config_rejects_out_of_range qrecoverd_check_config_rejects_missing_file
  qrecoverd_rejects_unknown_arguments qrecoverd_has_no_test_hooks PROPERTIES LABELS "unit;arm64")

# Without real-time privileges (no capabilities, a 64 KiB RLIMIT_MEMLOCK and
# RLIMIT_RTPRIO 0) the daemon says so and refuses to start, unless the
# configuration allows a non-real-time run.
set(unprivileged setpriv --bounding-set=-all --inh-caps=-all
                 prlimit --memlock=65536:65536 --rtprio=0:0)
add_test(NAME qrecoverd_refuses_to_start_without_realtime
  COMMAND ${expect} 1 "cannot lock memory .*refusing to start \\(loop.allow_non_realtime = false\\)"
          ${unprivileged} ${qrecoverd} --config ${CMAKE_SOURCE_DIR}/config/qrecoverd.toml)
add_test(NAME qrecoverd_non_realtime_run_goes_on_to_open_the_bus
  COMMAND ${expect} 1 "cannot open the ESC bus: SocketCAN interface \"qrnosuchcan0\""
          ${unprivileged} ${qrecoverd} --config ${CMAKE_CURRENT_SOURCE_DIR}/data/non_realtime.toml)
set_tests_properties(qrecoverd_refuses_to_start_without_realtime
  qrecoverd_non_realtime_run_goes_on_to_open_the_bus PROPERTIES LABELS unit)

qrecover_add_gtest(period_scheduler_test
  SOURCES period_scheduler_test.cpp
  LIBS qrecover_realtime
  LABELS unit)

qrecover_add_gtest(cycle_csv_recorder_test
  SOURCES cycle_csv_recorder_test.cpp
  LIBS qrecover_records qrecover_test_support
  LABELS unit)

# The flight-state file and the systemd service thread's decisions (watchdog, READY, STATUS).
qrecover_add_gtest(flight_state_test
  SOURCES flight_state_test.cpp
  LIBS qrecover_shell
  LABELS unit)
