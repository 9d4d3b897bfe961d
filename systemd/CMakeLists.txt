# `cmake --install`: the systemd units, the user, the udev rules, the CAN network and the
# sysctl settings (cmake/Install.cmake; each program's rule is beside its target). The units name
# /usr/bin/...: install with CMAKE_INSTALL_PREFIX=/usr (the default of a package build).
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
