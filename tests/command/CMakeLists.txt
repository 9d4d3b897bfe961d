# Tests of the command socket (daemon/command/) and of qrecoverctl.
qrecover_add_gtest(command_protocol_test
  SOURCES CommandProtocolTest.cpp LineAssemblerTest.cpp
  LIBS qrecover_command
  LABELS unit)

# The board and the server are where threads meet (server, telemetry, loop),
# so their tests also run under ThreadSanitizer.
qrecover_add_gtest(status_board_test
  SOURCES StatusBoardTest.cpp
  LIBS qrecover_command
  LABELS unit tsan)

# End to end: the server on a socket in a temp dir, a fake loop behind its ring, qrecoverctl
# run as a subprocess, and clients forked as `nobody` for the permission checks.
qrecover_add_gtest(command_server_test
  SOURCES CommandServerTest.cpp QrecoverctlTest.cpp CommandAccessTest.cpp KillPriorityTest.cpp
          CommandTestSupport.cpp
  LIBS qrecover_command qrecover_loop_core
  LABELS unit tsan)
target_compile_definitions(command_server_test PRIVATE
  QRECOVERCTL_PATH="$<TARGET_FILE:qrecoverctl>")
add_dependencies(command_server_test qrecoverctl)
