# Helpers shared by the tests (never linked into the product).
add_library(qrecover_test_support STATIC VcanLink.cpp Subprocess.cpp BusCapture.cpp CsvTable.cpp EscTrace.cpp
  PageFaultSampler.cpp ShippedFiles.cpp)
qrecover_target_defaults(qrecover_test_support)
target_link_libraries(qrecover_test_support PUBLIC Threads::Threads PRIVATE qrecover_shipped_config_file)

# Linked only into the binaries that prove a path allocates nothing: it
# replaces the global allocation functions of the whole binary.
add_library(qrecover_alloc_counter OBJECT AllocationCounter.cpp)
qrecover_target_defaults(qrecover_alloc_counter)

qrecover_add_gtest(csv_table_test
  SOURCES CsvTableTest.cpp
  LIBS qrecover_test_support
  LABELS unit)
