# qrecover-emu, the vehicle emulator of the hardware-in-the-loop tests: the four DroneCAN ESCs and
# the ICM-42688-P (imu/: register model and CUSE spidev server), driven by the plant of a scenario
# (tools/plant). The models are pure (libraries, tested in-process); the executable runs them at
# 1 kHz on a SocketCAN interface and serves the IMU as /dev/<name>.
add_subdirectory(imu)

add_library(qrecover_emulator STATIC EmulatedEsc.cpp EmuOptions.cpp EscBank.cpp FaultyCanTransport.cpp
  TraceWriter.cpp)
qrecover_target_defaults(qrecover_emulator)
target_link_libraries(qrecover_emulator PUBLIC qrecover_dronecan PRIVATE qrecover_cli)

# The plant, the IMU model and the register model coupled (pure; in-process tests use it too).
add_library(qrecover_vehicle_emulator STATIC VehicleEmulator.cpp FaultInjector.cpp)
qrecover_target_defaults(qrecover_vehicle_emulator)
target_link_libraries(qrecover_vehicle_emulator PUBLIC qrecover_plant qrecover_emu_imu qrecover_dronecan
  qrecover_emulator)

add_executable(qrecover-emu qrecover_emu_main.cpp EmuCanFaults.cpp)
qrecover_target_defaults(qrecover-emu)
target_link_libraries(qrecover-emu PRIVATE
  qrecover_emulator qrecover_vehicle_emulator qrecover_emu_cuse qrecover_can qrecover_config)
# For hardware-in-the-loop benches: its own package (qrecover-emu), with the scenarios.
qrecover_install_program(qrecover-emu COMPONENT emulator)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/qrecover/scenarios
        COMPONENT emulator FILES_MATCHING PATTERN "*.toml")
