# The command socket: its text protocol, the board where the loop's replies and status land, and
# the server thread that carries requests into the loop's command ring.
add_library(qrecover_command STATIC
  CommandDispatcher.cpp
  CommandProtocol.cpp
  CommandReplies.cpp
  CommandServer.cpp
  ControlSocket.cpp
  LineAssembler.cpp
  PeerAccess.cpp
  StatusBoard.cpp)
qrecover_target_defaults(qrecover_command)
# Public: CommandServer's interface takes the config's Command section and runs a std::thread.
target_link_libraries(qrecover_command PUBLIC qrecover_config Threads::Threads)
# Records.cpp's names of states and reasons are the protocol's words too.
target_link_libraries(qrecover_command PUBLIC qrecover_records)
# CommandDispatcher.cpp checks its queue budget against the loop core's command limit.
target_link_libraries(qrecover_command PRIVATE qrecover_loop_core)
