# realtime/: the pieces of the real-time shell that programs other than qrecoverd run too (the
# loop bench, the in-process simulation, the real-time VM tests): the monotonic clock, the period
# scheduler and the loop over it, real-time thread setup, the loop core's sink into the record
# ring and the telemetry thread that drains it. Above the loop core (its ports), below
# daemon/shell/, which wires them into qrecoverd (docs/ARCHITECTURE.md, "Layers").
add_library(qrecover_realtime STATIC RealtimeSetup.cpp TelemetryThread.cpp)
qrecover_target_defaults(qrecover_realtime)
target_link_libraries(qrecover_realtime PUBLIC qrecover_loop_core qrecover_records Threads::Threads)
