# qrecover-top: its frame drawn from snapshots (pure), and the program itself in tmux against
# qrecoverd's own DDS publisher over the loopback interface (real Cyclone participants; the host
# has loopback, so no VM is needed).
qrecover_add_gtest(dashboard_render_test
  SOURCES dashboard_render_test.cpp
  LIBS qrecover_top
  LABELS unit)

add_executable(top_test_publisher top_test_publisher.cpp)
qrecover_target_defaults(top_test_publisher)
target_link_libraries(top_test_publisher PRIVATE qrecover_telemetry)

qrecover_add_gtest(top_tmux_test
  SOURCES top_tmux_test.cpp
  LIBS qrecover_test_support
  LABELS unit)
target_compile_definitions(top_tmux_test PRIVATE
  QRECOVER_TOP_PATH="$<TARGET_FILE:qrecover-top>"
  TOP_TEST_PUBLISHER_PATH="$<TARGET_FILE:top_test_publisher>")
add_dependencies(top_tmux_test qrecover-top top_test_publisher)

qrecover_add_gtest(top_cli_test
  SOURCES top_cli_test.cpp
  LIBS qrecover_test_support
  LABELS unit)
target_compile_definitions(top_cli_test PRIVATE QRECOVER_TOP_PATH="$<TARGET_FILE:qrecover-top>")
add_dependencies(top_cli_test qrecover-top)
