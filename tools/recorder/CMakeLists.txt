# qrecover-recorder: the onboard recorder, a Cyclone DDS subscriber writing flight files.
add_library(qrecover_recorder STATIC FlightRecorder.cpp RecorderOptions.cpp WriterTrust.cpp)
qrecover_target_defaults(qrecover_recorder)
target_link_libraries(qrecover_recorder PUBLIC qrecover_records)

add_executable(qrecover-recorder qrecover_recorder_main.cpp)
qrecover_target_defaults(qrecover-recorder)
target_link_libraries(qrecover-recorder PRIVATE qrecover_recorder qrecover_telemetry)
qrecover_install_program(qrecover-recorder)
