# `cmake --install`: the programs a vehicle or a bench runs, the configuration and its guard
# table, the systemd units, the user, the udev rule and the CAN network. The units name
# /usr/bin/...: install with CMAKE_INSTALL_PREFIX=/usr (the default of a package build).
include(GNUInstallDirs)

install(TARGETS qrecoverd qrecoverctl qrecover-esc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The emulated vehicle, for hardware-in-the-loop benches: its own package (qrecover-emu).
install(TARGETS qrecover-emu RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT emulator)
# The onboard recorder and the replay of its recordings.
install(TARGETS qrecover-recorder qrecover-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# /etc/qrecover, whatever the prefix (qrecoverd's default --config is /etc/qrecover/qrecoverd.toml):
# the shipped configuration and the guard table computed for it (reachability.guard_table is
# relative to the config's directory). An operator's edited qrecoverd.toml is a conffile.
install(FILES ${CMAKE_SOURCE_DIR}/config/qrecoverd.toml ${CMAKE_SOURCE_DIR}/config/guard_recovery.qrt
        DESTINATION /etc/qrecover)

install(FILES qrecoverd.service DESTINATION lib/systemd/system)
install(FILES qrecover-emu.service DESTINATION lib/systemd/system COMPONENT emulator)
install(FILES qrecover-recorder.service DESTINATION lib/systemd/system)
install(FILES sysusers.d/qrecover.conf DESTINATION lib/sysusers.d)
install(FILES udev/60-qrecover-spidev.rules udev/60-qrecover-cpu-dma-latency.rules
  DESTINATION lib/udev/rules.d)
install(FILES network/80-qrecover-can.network DESTINATION lib/systemd/network)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sysctl.d)
  install(DIRECTORY sysctl.d/ DESTINATION lib/sysctl.d FILES_MATCHING PATTERN "*.conf")
endif()

install(DIRECTORY ${CMAKE_SOURCE_DIR}/tools/emulator/scenarios/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/qrecover/scenarios COMPONENT emulator
        FILES_MATCHING PATTERN "*.toml")
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/docs/OPERATIONS.md
              ${CMAKE_SOURCE_DIR}/docs/CONFIG.md ${CMAKE_SOURCE_DIR}/docs/FAULTS.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
