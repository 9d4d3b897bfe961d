# Tests that need SocketCAN: labelled `vcan`, run by tools/test inside the
# test VM (tools/vm-run), where none may be skipped.
qrecover_add_gtest(vcan_smoke_test
  SOURCES vcan_smoke_test.cpp
  LIBS qrecover_test_support
  LABELS vcan)

# SocketCanTransport on vcan: send/receive, the data-type filter, kernel
# stamps, SO_RXQ_OVFL, error frames, a full tbf queue, the link going down.
qrecover_add_gtest(socketcan_test
  SOURCES
    socketcan_error_frame_test.cpp
    socketcan_link_test.cpp
    socketcan_overflow_test.cpp
    socketcan_queue_full_test.cpp
    socketcan_transport_test.cpp
  LIBS qrecover_can qrecover_test_support
  LABELS vcan)

# qrecover-emu on vcan: its four ESCs armed and commanded by an EscLink over SocketCAN, and its
# --trace showing the outputs forced to zero 250 ms after the master falls silent.
qrecover_add_gtest(emu_vcan_test
  SOURCES emu_esc_test.cpp
  LIBS qrecover_esc_link_config qrecover_can qrecover_test_support
  LABELS vcan)
target_compile_definitions(emu_vcan_test PRIVATE
  QRECOVER_EMU_PATH="$<TARGET_FILE:qrecover-emu>"
  QRECOVER_SHIPPED_CONFIG="${CMAKE_SOURCE_DIR}/config/qrecoverd.toml")
add_dependencies(emu_vcan_test qrecover-emu)

# qrecover-esc on vcan: the frames of `raw` decoded bit by bit, its refusal while another process
# sends RawCommand, and `motor` spinning one ESC of qrecover-emu.
qrecover_add_gtest(esc_bench_vcan_test
  SOURCES esc_bench_test.cpp
  LIBS qrecover_can qrecover_test_support
  LABELS vcan)
target_compile_definitions(esc_bench_vcan_test PRIVATE
  QRECOVER_ESC_PATH="$<TARGET_FILE:qrecover-esc>"
  QRECOVER_EMU_PATH="$<TARGET_FILE:qrecover-emu>"
  QRECOVER_SHIPPED_CONFIG="${CMAKE_SOURCE_DIR}/config/qrecoverd.toml")
add_dependencies(esc_bench_vcan_test qrecover-esc qrecover-emu)

# qrecoverd end to end: qrecover-emu's ESCs, the daemon, qrecoverctl and a
# lossless capture: one RawCommand per cycle, broadcast rates, arming,
# shutdown order, and the ESCs stopping after kill -9.
qrecover_add_gtest(daemon_vcan_test
  SOURCES daemon_test.cpp
  LIBS qrecover_dronecan qrecover_test_support
  LABELS vcan)
target_compile_definitions(daemon_vcan_test PRIVATE
  QRECOVERD_PATH="$<TARGET_FILE:qrecoverd>"
  QRECOVERCTL_PATH="$<TARGET_FILE:qrecoverctl>"
  QRECOVER_ESC_PATH="$<TARGET_FILE:qrecover-esc>"
  QRECOVER_EMU_PATH="$<TARGET_FILE:qrecover-emu>")
add_dependencies(daemon_vcan_test qrecoverd qrecoverctl qrecover-emu qrecover-esc)
qrecover_test_uses_hooks(daemon_vcan_test)

# The real-time shell's loop on SocketCAN: no system call outside its
# allow-list (seccomp), no allocation and no page fault after warm-up.
qrecover_add_gtest(loop_realtime_vcan_test
  SOURCES loop_realtime_test.cpp
  LIBS qrecover_realtime qrecover_esc_link_config qrecover_can qrecover_spidev qrecover_config
    qrecover_test_support qrecover_alloc_counter
  LABELS vcan)
target_compile_definitions(loop_realtime_vcan_test PRIVATE
  QRECOVER_EMU_PATH="$<TARGET_FILE:qrecover-emu>")
add_dependencies(loop_realtime_vcan_test qrecover-emu)

# What the shell asks of the kernel (CPU wake-up latency, memory locking) on a Debian kernel.
qrecover_add_gtest(realtime_setup_vcan_test
  SOURCES realtime_setup_test.cpp
  LIBS qrecover_realtime
  LABELS vcan)

# The IMU path end to end: qrecover-emu's ICM-42688-P served as spidev (CUSE) in a prescribed
# hover, qrecoverd reading it; samples at the ODR, tilt against the emulator's ground truth.
qrecover_add_gtest(imu_hover_vcan_test
  SOURCES imu_hover_test.cpp
  LIBS qrecover_test_support Eigen3::Eigen
  LABELS vcan)
target_compile_definitions(imu_hover_vcan_test PRIVATE
  QRECOVERD_PATH="$<TARGET_FILE:qrecoverd>"
  QRECOVERCTL_PATH="$<TARGET_FILE:qrecoverctl>"
  QRECOVER_EMU_PATH="$<TARGET_FILE:qrecover-emu>"
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")
add_dependencies(imu_hover_vcan_test qrecoverd qrecoverctl qrecover-emu)

# Fault scripts (tools/emulator/scenarios/faults/) played by qrecover-emu over vcan and spidev,
# the daemon's journal lines checked.
qrecover_add_gtest(fault_scenario_vcan_test
  SOURCES fault_scenario_test.cpp
  LIBS qrecover_test_support
  LABELS vcan)
target_compile_definitions(fault_scenario_vcan_test PRIVATE
  QRECOVERD_PATH="$<TARGET_FILE:qrecoverd>"
  QRECOVERCTL_PATH="$<TARGET_FILE:qrecoverctl>"
  QRECOVER_EMU_PATH="$<TARGET_FILE:qrecover-emu>"
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")
add_dependencies(fault_scenario_vcan_test qrecoverd qrecoverctl qrecover-emu)
qrecover_test_uses_hooks(fault_scenario_vcan_test)
