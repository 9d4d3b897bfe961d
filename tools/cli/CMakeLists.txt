# qrecover_cli: CLI11 (libcli11-dev, header-only) with the tools' conventions for their command
# lines. qrecoverd keeps its own minimal parser (daemon/shell/DaemonOptions.cpp), which is fuzzed.
add_library(qrecover_cli STATIC CommandLine.cpp)
qrecover_target_defaults(qrecover_cli)
target_link_libraries(qrecover_cli PUBLIC CLI11::CLI11)
