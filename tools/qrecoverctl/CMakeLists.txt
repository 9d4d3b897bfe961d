# qrecoverctl: the operator's command-line client of qrecoverd's command socket.
add_executable(qrecoverctl qrecoverctl_main.cpp CtlArgs.cpp CtlClient.cpp)
qrecover_target_defaults(qrecoverctl)
# qrecover_command for the protocol's parser and formatters (the same code as the daemon's),
# qrecover_config for the default socket path.
target_link_libraries(qrecoverctl PRIVATE qrecover_command qrecover_config qrecover_cli)
qrecover_install_program(qrecoverctl)
