# `cmake --graphviz=FILE` (docs/ARCHITECTURE.md, "Layers"): the project's own libraries and
# programs, without the tests, the fuzz targets and the external libraries, in one file.
set(GRAPHVIZ_GRAPH_NAME "qrecover")
set(GRAPHVIZ_EXTERNAL_LIBS FALSE)
set(GRAPHVIZ_GENERATE_PER_TARGET FALSE)
set(GRAPHVIZ_GENERATE_DEPENDERS FALSE)
set(GRAPHVIZ_IGNORE_TARGETS
  "_test$;^fuzz_;^qrecover_test_;^test_;_listener$;^top_test_;^qrecover_warnings$")
