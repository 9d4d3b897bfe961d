# daemon/: qrecoverd. core/ is the loop core (no I/O of its own), command/
# the command socket, shell/ the real-time shell that does the I/O and timing.
add_subdirectory(core)
add_subdirectory(command)

# The cycle CSV (qrecoverd --record, qrecover-recorder, qrecover-replay): format and reader.
add_library(qrecover_cycle_csv STATIC shell/CycleCsvRecorder.cpp)
qrecover_target_defaults(qrecover_cycle_csv)
target_link_libraries(qrecover_cycle_csv PUBLIC qrecover_loop_core)

# The flight-state file a daemon leaves for its successor (also the fuzz target's).
add_library(qrecover_flight_state STATIC shell/FlightStateFile.cpp)
qrecover_target_defaults(qrecover_flight_state)
target_link_libraries(qrecover_flight_state PUBLIC qrecover_loop_core)

add_library(qrecover_shell STATIC
  shell/DaemonOptions.cpp
  shell/Daemon.cpp
  shell/JournalLogger.cpp
  shell/RealtimeSetup.cpp
  shell/ServiceSupervisor.cpp
  shell/TelemetryThread.cpp)
qrecover_target_defaults(qrecover_shell)
target_link_libraries(qrecover_shell PUBLIC
  qrecover_flight_state qrecover_cycle_csv qrecover_loop_core qrecover_command qrecover_esc_link_config qrecover_can qrecover_config
  qrecover_telemetry PkgConfig::SYSTEMD Threads::Threads)

add_executable(qrecoverd qrecoverd_main.cpp)
qrecover_target_defaults(qrecoverd)
target_link_libraries(qrecoverd PRIVATE qrecover_shell)
