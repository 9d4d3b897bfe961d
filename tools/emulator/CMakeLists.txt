# qrecover-emu, the vehicle emulator of the hardware-in-the-loop tests. So far: the four DroneCAN
# ESCs. The models are pure (library qrecover_emulator, tested on the in-process bus); the
# executable runs them at 1 kHz on a SocketCAN interface.
add_library(qrecover_emulator STATIC EmulatedEsc.cpp EmuOptions.cpp EscBank.cpp TraceWriter.cpp)
qrecover_target_defaults(qrecover_emulator)
target_link_libraries(qrecover_emulator PUBLIC qrecover_dronecan)

add_executable(qrecover-emu qrecover_emu_main.cpp)
qrecover_target_defaults(qrecover-emu)
target_link_libraries(qrecover-emu PRIVATE qrecover_emulator qrecover_can qrecover_config)

add_subdirectory(imu)
