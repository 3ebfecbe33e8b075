# SPDX-License-Identifier: BSD-3-Clause
quad_library(imu
  SOURCES sensor_bus.cpp orientation.cpp adxl345.cpp l3g4200d.cpp hmc5883l.cpp bmp085.cpp imu.cpp
  DEPENDS hal quad_types)
