# SPDX-License-Identifier: BSD-3-Clause
# The SD card at the bus level (sd_card_model.h, a hal::fake::SpiDevice backed by an image file).
# Register-level models of the GY-80 chips (ADXL345, L3G4200D, HMC5883L, BMP085), as I2C slaves
# behind hal::fake::I2cDevice: used by the host tests on the fake bus and by the simulator on
# simavr's TWI. They read no clock; time comes in through set_time_us().
quad_host_library(quad_devices
  SOURCES register_device.cpp adxl345_model.cpp l3g4200d_model.cpp hmc5883l_model.cpp
          bmp085_model.cpp gy80_board.cpp sd_card_model.cpp
  LIBS imu)
