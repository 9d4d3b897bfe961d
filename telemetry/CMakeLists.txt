# telemetry/: qrecoverd's telemetry over Cyclone DDS (docs/TELEMETRY.md). The IDL is compiled by
# idlc into C types; qrecover_telemetry maps the loop's records onto them and publishes them from
# the normal-priority telemetry thread. Linked by the daemon's shell and the tools, never by the
# loop core.
idlc_generate(TARGET qrecover_msgs_idl FILES qrecover_msgs.idl)

# The generated C compiled once, here, without the project's warnings (it is not our code):
# privately, since the sources of idlc_generate's interface target would otherwise be compiled
# again into every target that links this one.
add_library(qrecover_msgs STATIC)
target_link_libraries(qrecover_msgs PRIVATE qrecover_msgs_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(qrecover_msgs PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

# The version and commit the daemon reports in rt/qrecover/info, as of the configure run.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short HEAD
  OUTPUT_VARIABLE QRECOVER_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT QRECOVER_GIT_COMMIT)
  set(QRECOVER_GIT_COMMIT unknown)
endif()
configure_file(BuildInfo.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/telemetry/BuildInfo.hpp @ONLY)

add_library(qrecover_telemetry STATIC
  DdsDomain.cpp
  DdsPublisher.cpp
  DdsTelemetry.cpp
  LoopHealth.cpp
  RecordMapping.cpp)
qrecover_target_defaults(qrecover_telemetry)
target_include_directories(qrecover_telemetry PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(qrecover_telemetry PUBLIC qrecover_msgs qrecover_records qrecover_config)
