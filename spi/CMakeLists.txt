# spi/: the SPI peripherals. SpiBus.hpp is the interface every driver talks to; icm42688/ holds
# the ICM-42688-P register map, FIFO record codec and the daemon's driver (pure: no I/O of its
# own, no clock reads, no allocation in poll()).
add_library(qrecover_spi STATIC
  icm42688/FifoPacket.cpp
  icm42688/Icm42688Driver.cpp
  # SpidevBus (Linux spidev backend): added by its owner
)
qrecover_target_defaults(qrecover_spi)

# --- SpidevBus (owner: cuse) ---------------------------------------------------------------
# SpidevBus, the Linux spidev backend of SpiBus (the vehicle and every HIL test, where the
# emulator serves spidev through CUSE). A library of its own: kernel headers only.
add_library(qrecover_spidev STATIC SpidevBus.cpp)
qrecover_target_defaults(qrecover_spidev)
target_link_libraries(qrecover_spi PUBLIC qrecover_spidev)
# --- end SpidevBus ----------------------------------------------------------------------------
