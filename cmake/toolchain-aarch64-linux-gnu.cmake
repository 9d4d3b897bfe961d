# Cross build for the vehicle's arm64 computer on a Debian 12 amd64 host:
#   cmake -S . -B build-arm64 --toolchain cmake/toolchain-aarch64-linux-gnu.cmake
# Needs crossbuild-essential-arm64, the :arm64 -dev packages through multiarch and
# qemu-user-static (tools/lib/packages.sh: QRECOVER_ARM64_PACKAGES; tools/package installs them).
#
# The arm64 libraries and their CMake package files live in the multiarch directories
# (/usr/lib/aarch64-linux-gnu), beside the amd64 ones, and the headers are shared, so no
# sysroot is needed: CMake searches /usr/lib/aarch64-linux-gnu/cmake for the packages once it
# knows the library architecture. The tools that run during the build stay amd64: idlc
# (cyclonedds-tools; CycloneDDS's idlc_generate looks for it on the host's PATH when
# CMAKE_CROSSCOMPILING is set) and pkg-config, pointed at the arm64 .pc files below.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# pkg-config (libsystemd) reads the arm64 .pc files only.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)

# Libraries and headers of the target only; programs (idlc, git) from the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

# ctest runs the arm64 test binaries (and gtest_discover_tests lists their tests at build time)
# under qemu-user. -L: the arm64 dynamic loader and libc of the cross toolchain
# (libc6-arm64-cross); the other arm64 libraries come from the multiarch directories.
set(CMAKE_CROSSCOMPILING_EMULATOR /usr/bin/qemu-aarch64-static -L /usr/aarch64-linux-gnu)
