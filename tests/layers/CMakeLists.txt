# tools/check-layers (docs/ARCHITECTURE.md, "Layers"): the repository keeps its layer order, and
# a tree in which control/ includes daemon/core/ is refused, naming the file, the line and both
# layers.
set(expect ${CMAKE_SOURCE_DIR}/tests/support/expect-run)
add_test(NAME layers_repository_keeps_its_order
  COMMAND ${expect} 0 "check-layers: [0-9]+ files, every include within the layer order"
          ${CMAKE_SOURCE_DIR}/tools/check-layers ${CMAKE_SOURCE_DIR})
add_test(NAME layers_wrong_include_is_refused
  COMMAND ${expect} 1
          "control/Bad.hpp:3: includes daemon/core/Core.hpp \\(daemon/core/, layer 2\\) from control/ \\(layer 1\\)"
          ${CMAKE_SOURCE_DIR}/tools/check-layers ${CMAKE_CURRENT_SOURCE_DIR}/wrong_include)
set_tests_properties(layers_repository_keeps_its_order layers_wrong_include_is_refused
  PROPERTIES LABELS unit)
