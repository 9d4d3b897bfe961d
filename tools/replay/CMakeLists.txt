# qrecover-replay: a recording through the daemon's loop core over replay ports.
add_library(qrecover_replay STATIC Recording.cpp Replay.cpp ReplayPorts.cpp)
qrecover_target_defaults(qrecover_replay)
target_link_libraries(qrecover_replay PUBLIC
  qrecover_loop_core qrecover_records qrecover_esc_link_config)

add_executable(qrecover-replay qrecover_replay_main.cpp)
qrecover_target_defaults(qrecover-replay)
target_link_libraries(qrecover-replay PRIVATE qrecover_replay qrecover_config qrecover_cli)
qrecover_install_program(qrecover-replay)
