# qrecover-esc, the ESC bench tool (like PX4's actuator test): raw commands, one motor, or the
# ESCs' reports, over the ESC link on SocketCAN. The run's logic (BenchSession) and the command
# line are a library, tested on the in-process bus.
add_library(qrecover_esc_bench STATIC BenchSession.cpp EscBenchOptions.cpp EscReportText.cpp)
qrecover_target_defaults(qrecover_esc_bench)
target_link_libraries(qrecover_esc_bench PUBLIC qrecover_esc_link PRIVATE qrecover_cli)

add_executable(qrecover-esc qrecover_esc_main.cpp)
qrecover_target_defaults(qrecover-esc)
target_link_libraries(qrecover-esc PRIVATE qrecover_esc_bench qrecover_esc_link_config qrecover_can)
qrecover_install_program(qrecover-esc)
