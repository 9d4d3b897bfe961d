# qrecover-plot: a Python 3 script (Debian's python3-matplotlib), installed as it is.
install(PROGRAMS qrecover-plot DESTINATION ${CMAKE_INSTALL_BINDIR})
