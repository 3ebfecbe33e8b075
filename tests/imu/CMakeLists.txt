# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(imu_test
  SOURCES bmp085_compensation_test.cpp drivers_test.cpp imu_test.cpp orientation_test.cpp
  LIBS imu quad_devices hal)

# The drivers and the estimator against corrupted sensor data (see imu_fuzz.cpp).
quad_fuzz(imu_fuzz
  SOURCES imu_fuzz.cpp
          ../../libs/imu/sensor_bus.cpp ../../libs/imu/orientation.cpp ../../libs/imu/adxl345.cpp
          ../../libs/imu/l3g4200d.cpp ../../libs/imu/hmc5883l.cpp ../../libs/imu/bmp085.cpp
          ../../libs/imu/imu.cpp ../../libs/attitude/attitude.cpp
          ../../tools/devices/register_device.cpp ../../tools/devices/adxl345_model.cpp
          ../../tools/devices/l3g4200d_model.cpp ../../tools/devices/hmc5883l_model.cpp
          ../../tools/devices/bmp085_model.cpp ../../tools/devices/gy80_board.cpp
          ../../hal/common/hal_common.cpp ../../hal/host/clock_host.cpp ../../hal/host/i2c_host.cpp
          ../../hal/host/misc_host.cpp ../../hal/host/uart_host.cpp
  INCLUDES ../../libs/imu ../../libs/attitude ../../libs/types ../../tools/devices
           ../../hal/include ../../hal/common ../../hal/host
  SECONDS 15)
