# control/from_config/: the controllers and the recovery guard's model from the config, for the
# loop core, the guard table's loader and the offline solver alike (none needs the other).
add_library(qrecover_control_from_config STATIC ControllerFromConfig.cpp)
qrecover_target_defaults(qrecover_control_from_config)
target_link_libraries(qrecover_control_from_config PUBLIC qrecover_control qrecover_config
  PRIVATE qrecover_dronecan)
