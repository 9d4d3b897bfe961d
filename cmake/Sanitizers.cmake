# Sanitizer builds: -DQRECOVER_ASAN=ON (address + undefined behaviour) or
# -DQRECOVER_TSAN=ON (threads). They exclude each other. -DQRECOVER_FUZZ=ON (with
# clang) instruments everything for libFuzzer under address and undefined
# behaviour sanitizers and adds the fuzz targets (tests/fuzz).
if(QRECOVER_ASAN AND QRECOVER_TSAN)
  message(FATAL_ERROR "QRECOVER_ASAN and QRECOVER_TSAN cannot be combined")
endif()
if(QRECOVER_ASAN)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12's flow analysis reports false maybe-uninitialized warnings in
  # std::variant code once ASan instruments it; keep them visible, not fatal.
  add_compile_options(-Wno-error=maybe-uninitialized)
endif()
if(QRECOVER_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(QRECOVER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "QRECOVER_FUZZ needs clang (CXX=clang++-14): libFuzzer is part of compiler-rt")
  endif()
  if(QRECOVER_ASAN OR QRECOVER_TSAN)
    message(FATAL_ERROR "QRECOVER_FUZZ brings its own sanitizers")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
