cmake_minimum_required(VERSION 3.25)
project(qrecover VERSION 0.1.0 LANGUAGES C CXX)

# qrecover: collision-recovery flight daemon for a quadrotor.
# One library per folder of the design: the pure cores (estimation/, control/),
# the hardware protocols (can/), the configuration (config/) and the runtime
# shell (daemon/). Tools and the plant emulator live under tools/.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(QRECOVER_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QRECOVER_TSAN "Build with ThreadSanitizer" OFF)
option(QRECOVER_FUZZ "Build the libFuzzer targets (clang)" OFF)
option(QRECOVER_BUILD_TESTS "Build the tests" ON)
# qrecoverd-test-hooks: qrecoverd with the --test-only-* options (a stalled or busy loop, a longer
# resume window) that the VM and systemd tests use. tools/test sets it; the packages never do, and
# it adds a program of its own: qrecoverd itself never has the hooks.
option(QRECOVER_TEST_HOOKS "Also build qrecoverd-test-hooks (never installed)" OFF)

include(cmake/Warnings.cmake)
# No path of the build machine in what ships: __FILE__ (sd_journal_send's CODE_FILE, for one) and
# the debug information name the sources from the repository's root, as Debian's
# dpkg-buildflags does (tests/packaging/check-deb greps the packaged programs for the path).
add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}/= -ffile-prefix-map=${PROJECT_BINARY_DIR}/=)
include(cmake/Sanitizers.cmake)
include(cmake/Testing.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus 3 REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)  # qrecover-reach --png (tools/reach/Png.hpp)
find_package(CLI11 2 REQUIRED)  # the tools' command lines (tools/cli)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# Install rules without a COMPONENT belong to the vehicle's package (cmake/Packaging.cmake).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME qrecoverd)
include(cmake/Install.cmake)

# Every project header is included by its path from the repository root,
# e.g. #include "can/dronecan/Frame.hpp", so an include names its module.
set(QRECOVER_INCLUDE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(can)
add_subdirectory(spi)
add_subdirectory(estimation)
add_subdirectory(control)
add_subdirectory(config)
add_subdirectory(records)
add_subdirectory(telemetry)
add_subdirectory(realtime)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(systemd)

if(QRECOVER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The documents beside the vehicle's programs.
install(FILES README.md docs/OPERATIONS.md docs/CONFIG.md docs/FAULTS.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# `cpack` (tools/package): the .deb packages of what `cmake --install` installs.
include(cmake/Packaging.cmake)
