# daemon/: qrecoverd. core/ is the loop core (no I/O of its own), command/
# the command socket, shell/ the real-time shell that does the I/O and timing.
add_subdirectory(core)
add_subdirectory(command)

# The flight-state file a daemon leaves for its successor (also the fuzz target's).
add_library(qrecover_flight_state STATIC shell/FlightStateFile.cpp)
qrecover_target_defaults(qrecover_flight_state)
target_link_libraries(qrecover_flight_state PUBLIC qrecover_loop_core)

set(shell_sources
  shell/DaemonOptions.cpp
  shell/Daemon.cpp
  shell/JournalLogger.cpp
  shell/ServiceSupervisor.cpp)
# qrecover_shell_library(NAME): the real-time shell as library NAME.
function(qrecover_shell_library name)
  add_library(${name} STATIC ${shell_sources})
  qrecover_target_defaults(${name})
  target_link_libraries(${name} PUBLIC
    qrecover_flight_state qrecover_realtime qrecover_records qrecover_loop_core qrecover_command
    qrecover_esc_link_config qrecover_can qrecover_config qrecover_telemetry PkgConfig::SYSTEMD
    Threads::Threads)
endfunction()

qrecover_shell_library(qrecover_shell)
add_executable(qrecoverd qrecoverd_main.cpp)
qrecover_target_defaults(qrecoverd)
target_link_libraries(qrecoverd PRIVATE qrecover_shell)
qrecover_install_program(qrecoverd)

# The same daemon with the test hooks compiled in (QRECOVER_TEST_HOOKS in realtime/TestFaults.hpp):
# the shell built a second time, so that no line of the hooks reaches qrecoverd. realtime/ is
# built once: the hooks are in RealtimeLoop.hpp, a template that Daemon.cpp instantiates.
if(QRECOVER_TEST_HOOKS)
  qrecover_shell_library(qrecover_shell_test_hooks)
  target_compile_definitions(qrecover_shell_test_hooks PUBLIC QRECOVER_TEST_HOOKS=1)
  add_executable(qrecoverd-test-hooks qrecoverd_main.cpp)
  qrecover_target_defaults(qrecoverd-test-hooks)
  target_link_libraries(qrecoverd-test-hooks PRIVATE qrecover_shell_test_hooks)
endif()
