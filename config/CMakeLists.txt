# The configuration: qrecoverd.toml read with toml++ into one typed Config, validated against
# the schema table (Schema.cpp), which also yields the defaults and the documentation.
add_library(qrecover_config
  BoundedFile.cpp
  ConfigError.cpp
  ConfigLoader.cpp
  ConfigReport.cpp
  Constraint.cpp
  CrossFieldChecks.cpp
  Defaults.cpp
  ErrorList.cpp
  Schema.cpp
  SchemaDoc.cpp
  TomlRead.cpp
  Value.cpp)
qrecover_target_defaults(qrecover_config)
# Private: no public header names toml++, so users of the config need not know the parser.
target_link_libraries(qrecover_config PRIVATE tomlplusplus::tomlplusplus)

# /etc/qrecover, whatever the prefix (qrecoverd's default --config is /etc/qrecover/qrecoverd.toml):
# the shipped configuration and the guard table computed for it (reachability.guard_table is
# relative to the config's directory). An operator's edited qrecoverd.toml is a conffile.
install(FILES qrecoverd.toml guard_recovery.qrt DESTINATION /etc/qrecover)

# Prints the schema as markdown (docs/CONFIG.md) or as the example config/qrecoverd.toml.
add_executable(qrecover-config-doc doc_main.cpp)
qrecover_target_defaults(qrecover-config-doc)
target_link_libraries(qrecover-config-doc PRIVATE qrecover_config)

# The source tree's config/qrecoverd.toml (ShippedConfigFile.hpp), for development tools and tests
# only: an installed program finds its files beside the config it is given.
add_library(qrecover_shipped_config_file INTERFACE)
target_compile_definitions(qrecover_shipped_config_file INTERFACE
  QRECOVER_SHIPPED_CONFIG_FILE="${PROJECT_SOURCE_DIR}/config/qrecoverd.toml")
