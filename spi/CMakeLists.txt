# spi/: the SPI peripherals. SpiBus.hpp is the interface every driver talks to; icm42688/ holds
# the ICM-42688-P register map, FIFO record codec and the daemon's driver (pure: no I/O of its
# own, no clock reads, no allocation in poll()).
add_library(qrecover_spi STATIC
  icm42688/FifoPacket.cpp
  icm42688/Icm42688Driver.cpp
  # SpidevBus (Linux spidev backend): added by its owner
)
qrecover_target_defaults(qrecover_spi)
