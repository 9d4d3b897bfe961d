# records/: what leaves the loop and how it is kept. The cycle and event records, the commands
# they carry, the consumer interface of the normal-priority side and the cycle CSV (format and
# reader). Below the loop core, the telemetry and the tools, so that each of them can take a
# record without including the others (docs/ARCHITECTURE.md, "Layers").
add_library(qrecover_records STATIC Records.cpp CycleCsvRecorder.cpp)
qrecover_target_defaults(qrecover_records)
target_link_libraries(qrecover_records PUBLIC qrecover_control)
