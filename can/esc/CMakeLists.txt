# The ESC link: the daemon's (master's) side of the DroneCAN ESC protocol, over any CanTransport.
# Pure: the transport does the I/O, time is passed in.
add_library(qrecover_esc_link STATIC EscLink.cpp RebootCorroboration.cpp)
qrecover_target_defaults(qrecover_esc_link)
target_link_libraries(qrecover_esc_link PUBLIC qrecover_dronecan)

# The EscLinkConfig a validated qrecoverd.toml gives; separate so the link itself stays free of
# the config loader.
add_library(qrecover_esc_link_config STATIC EscLinkFromConfig.cpp)
qrecover_target_defaults(qrecover_esc_link_config)
target_link_libraries(qrecover_esc_link_config PUBLIC qrecover_esc_link qrecover_config)
