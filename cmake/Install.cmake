# What `cmake --install` puts where, and in which package: every install rule stands beside the
# target or the files it installs, with its component (qrecoverd, the vehicle's package, unless
# it says otherwise; emulator, the bench's qrecover-emu). cmake/Packaging.cmake makes one Debian
# package of each component and builds what these rules listed.
include(GNUInstallDirs)

# qrecover_install_program(TARGET [COMPONENT C]): TARGET's executable into bin/, in C's package,
# and among the programs `packaged_programs` builds (tools/package's cross build builds only
# those).
function(qrecover_install_program target)
  cmake_parse_arguments(arg "" "COMPONENT" "" ${ARGN})
  if(NOT arg_COMPONENT)
    set(arg_COMPONENT ${CMAKE_INSTALL_DEFAULT_COMPONENT_NAME})
  endif()
  install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${arg_COMPONENT})
  set_property(GLOBAL APPEND PROPERTY QRECOVER_PACKAGED_PROGRAMS ${target})
endfunction()
