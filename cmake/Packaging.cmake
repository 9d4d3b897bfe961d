# Debian packages of what `cmake --install` installs (tools/package builds them; `cpack -G DEB`
# in a build tree configured with CMAKE_INSTALL_PREFIX=/usr, the default here):
#   qrecoverd     the vehicle's package: qrecoverd, qrecoverctl, qrecover-esc, /etc/qrecover (the
#                 configuration and its guard table, conffiles), qrecoverd.service, the user, the
#                 udev rule, the CAN network, the sysctl settings, the docs. Every install() rule
#                 without a COMPONENT lands here (CMAKE_INSTALL_DEFAULT_COMPONENT_NAME).
#   qrecover-emu  hardware-in-the-loop benches only: the emulated vehicle, its unit and the
#                 scenarios (install rules with COMPONENT emulator). Kept off the vehicle: it
#                 pulls in libfuse3 and its unit must never run beside a real vehicle.
# One build tree makes the packages of its own architecture: amd64 natively, arm64 in a tree
# configured with cmake/toolchain-aarch64-linux-gnu.cmake.
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
# One package per install component (cmake/Install.cmake): this file is included after every
# install rule.
get_cmake_property(CPACK_COMPONENTS_ALL COMPONENTS)
set(CPACK_PACKAGE_NAME qrecover)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "qrecover maintainers <maintainers@users.noreply.qrecover.example>")
set(CPACK_PACKAGE_VENDOR qrecover)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Stripped programs; their debug information in qrecoverd-dbgsym and qrecover-emu-dbgsym (.ddeb),
# for reading a core dump or a backtrace from the vehicle. CPack splits it off with the target's
# objcopy (aarch64-linux-gnu-objcopy in the cross build).
set(CPACK_DEBIAN_DEBUGINFO_PACKAGE ON)
set(CPACK_OBJCOPY_EXECUTABLE ${CMAKE_OBJCOPY})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/packages)

# The Debian architecture of the binaries this tree builds.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  set(qrecover_deb_arch amd64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(qrecover_deb_arch arm64)
else()
  message(WARNING "no Debian architecture known for ${CMAKE_SYSTEM_PROCESSOR}: cpack will not run")
  set(qrecover_deb_arch unknown)
endif()
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${qrecover_deb_arch})

# Depends from the binaries' shared libraries (dpkg-shlibdeps). In a cross build dpkg-shlibdeps
# must look for the arm64 libraries (in /usr/lib/aarch64-linux-gnu) with aarch64-linux-gnu-objdump:
# it does so when DEB_HOST_ARCH says arm64, which the project config file sets for cpack.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS OFF)
configure_file(${CMAKE_CURRENT_LIST_DIR}/CPackProjectConfig.cmake.in
  ${CMAKE_BINARY_DIR}/CPackProjectConfig.cmake @ONLY)
set(CPACK_PROJECT_CONFIG_FILE ${CMAKE_BINARY_DIR}/CPackProjectConfig.cmake)

# The maintainer scripts of PACKAGE (packaging/debian/*.in) for its UNITS, with the shell lines
# of SETUP_FILE (or none) run first on configure; their paths into OUT_VAR.
set(qrecover_debian_dir ${CMAKE_SOURCE_DIR}/packaging/debian)
function(qrecover_maintainer_scripts package units setup_file out_var)
  set(setup "")
  if(setup_file)
    file(READ ${setup_file} setup)
    string(REGEX REPLACE "\n$" "" setup "${setup}")
  endif()
  set(scripts "")
  foreach(script postinst prerm postrm)
    configure_file(${qrecover_debian_dir}/${script}.in
      ${CMAKE_BINARY_DIR}/packaging/${package}/${script} @ONLY)
    list(APPEND scripts ${CMAKE_BINARY_DIR}/packaging/${package}/${script})
  endforeach()
  set(${out_var} ${scripts} PARENT_SCOPE)
endfunction()

set(CPACK_DEBIAN_QRECOVERD_PACKAGE_NAME qrecoverd)
set(CPACK_DEBIAN_QRECOVERD_DESCRIPTION
 "collision-recovery flight daemon for a quadrotor
qrecoverd keeps a quadrotor flying through collisions: a 1 kHz SCHED_FIFO loop reads the
ICM-42688-P over spidev, estimates attitude, detects collisions, switches between the hybrid
recovery modes on guards computed offline from Hamilton-Jacobi reachable sets and commands
four DroneCAN ESCs over SocketCAN. This package installs the daemon, qrecoverctl, the ESC
bench tool qrecover-esc, the configuration in /etc/qrecover, the systemd service, its user,
the udev rule for the IMU and a systemd-networkd file for can0. The service is neither
enabled nor started on installation.")
# adduser is not needed: systemd-sysusers (systemd) makes the user.
set(CPACK_DEBIAN_QRECOVERD_PACKAGE_DEPENDS "systemd")
qrecover_maintainer_scripts(qrecoverd qrecoverd.service ${qrecover_debian_dir}/qrecoverd/setup.sh
  qrecoverd_scripts)
set(CPACK_DEBIAN_QRECOVERD_PACKAGE_CONTROL_EXTRA
  ${qrecover_debian_dir}/qrecoverd/conffiles ${qrecoverd_scripts})
set(CPACK_DEBIAN_QRECOVERD_PACKAGE_CONTROL_STRICT_PERMISSION ON)

set(CPACK_DEBIAN_EMULATOR_PACKAGE_NAME qrecover-emu)
set(CPACK_DEBIAN_EMULATOR_DESCRIPTION
 "emulated quadrotor for qrecoverd hardware-in-the-loop benches
qrecover-emu emulates the vehicle over the daemon's own protocols: four AM32 DroneCAN ESC
nodes on a CAN interface and an ICM-42688-P served as a spidev device through CUSE, driven by
a 6-DoF plant with bumper contact. With its systemd unit (never enabled, never to run beside a
real vehicle) and the scenarios, among them the paper's wall hits and the fault scripts.")
set(CPACK_DEBIAN_EMULATOR_PACKAGE_DEPENDS "qrecoverd (= ${PROJECT_VERSION})")
qrecover_maintainer_scripts(qrecover-emu qrecover-emu.service "" emulator_scripts)
set(CPACK_DEBIAN_EMULATOR_PACKAGE_CONTROL_EXTRA ${emulator_scripts})
set(CPACK_DEBIAN_EMULATOR_PACKAGE_CONTROL_STRICT_PERMISSION ON)

include(CPack)

# The programs the packages install, so that a tree that does not build everything (the arm64
# cross build: tools/package) can build just these before cpack: the list the install rules made
# (qrecover_install_program, cmake/Install.cmake).
get_property(qrecover_packaged_programs GLOBAL PROPERTY QRECOVER_PACKAGED_PROGRAMS)
add_custom_target(packaged_programs)
add_dependencies(packaged_programs ${qrecover_packaged_programs})
