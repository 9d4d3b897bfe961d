# qrecover-plot on the paper's 2.0 m/s wall hit flown in process by qrecover-sim: the figures
# exist, are PNGs of the size asked for and not blank, and the summary agrees with the CSV.
add_test(NAME plot_wall_2p0
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.py)
set_tests_properties(plot_wall_2p0 PROPERTIES
  LABELS unit
  ENVIRONMENT "QRECOVER_SIM=$<TARGET_FILE:qrecover-sim>;QRECOVER_PLOT=${CMAKE_SOURCE_DIR}/tools/plot/qrecover-plot;QRECOVER_SCENARIOS=${CMAKE_SOURCE_DIR}/tools/emulator/scenarios;QRECOVER_CONFIG=${CMAKE_SOURCE_DIR}/config/qrecoverd.toml")
