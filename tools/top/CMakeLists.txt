# qrecover-top: the live terminal dashboard over DDS. The frame is drawn by a pure function
# (DashboardRender), tested apart from DDS and the terminal.
add_library(qrecover_top STATIC DashboardRender.cpp TopSubscriber.cpp Terminal.cpp)
qrecover_target_defaults(qrecover_top)
target_link_libraries(qrecover_top PUBLIC qrecover_telemetry)

add_executable(qrecover-top qrecover_top_main.cpp)
qrecover_target_defaults(qrecover-top)
target_link_libraries(qrecover-top PRIVATE qrecover_top qrecover_config qrecover_cli)
qrecover_install_program(qrecover-top)
