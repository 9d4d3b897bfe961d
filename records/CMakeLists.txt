# records/: what leaves the loop and how it is kept. The cycle and event records, the commands
# they carry, the consumer interface of the normal-priority side and the cycle CSV (format and
# reader). Below the loop core, the telemetry and the tools, so that each of them can take a
# record without including the others (docs/ARCHITECTURE.md, "Layers").
add_library(qrecover_records STATIC Records.cpp CycleCsvRecorder.cpp)
qrecover_target_defaults(qrecover_records)
target_link_libraries(qrecover_records PUBLIC qrecover_control)

# The field table for readers, generated: build/docs/cycle-fields.md (docs/TELEMETRY.md). Not in
# a cross build, whose programs do not run on the build machine.
add_library(qrecover_cycle_fields_doc STATIC CycleFieldsDoc.cpp)
qrecover_target_defaults(qrecover_cycle_fields_doc)
target_link_libraries(qrecover_cycle_fields_doc PUBLIC qrecover_records)
add_executable(qrecover-cycle-fields cycle_fields_main.cpp)
qrecover_target_defaults(qrecover-cycle-fields)
target_link_libraries(qrecover-cycle-fields PRIVATE qrecover_cycle_fields_doc)
if(NOT CMAKE_CROSSCOMPILING)
  set(cycle_fields_md ${PROJECT_BINARY_DIR}/docs/cycle-fields.md)
  add_custom_command(OUTPUT ${cycle_fields_md}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/docs
    COMMAND qrecover-cycle-fields ${cycle_fields_md}
    DEPENDS qrecover-cycle-fields
    COMMENT "The cycle record's field table: docs/cycle-fields.md")
  add_custom_target(cycle_fields_doc ALL DEPENDS ${cycle_fields_md})
endif()
