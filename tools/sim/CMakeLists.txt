# The whole vehicle in process: the loop core (real IMU stage and ESC link) flying the plant over
# the in-process CAN bus and the ICM-42688-P register model. Tests, qrecover-sim and the Monte
# Carlo tool.
add_library(qrecover_sim STATIC ClosedLoopSim.cpp Experiment.cpp)
qrecover_target_defaults(qrecover_sim)
target_link_libraries(qrecover_sim PUBLIC
  qrecover_loop_core qrecover_realtime qrecover_vehicle_emulator qrecover_emulator qrecover_esc_link_config
  qrecover_can_memory qrecover_shipped_config_file)

add_executable(qrecover-sim qrecover_sim_main.cpp)
qrecover_target_defaults(qrecover-sim)
# qrecover_records for --record: the daemon's own CSV writer, so the columns are the daemon's.
target_link_libraries(qrecover-sim PRIVATE qrecover_sim qrecover_config qrecover_records qrecover_cli)
