# SPDX-License-Identifier: BSD-3-Clause
# The fits against the GY-80 chip models with known errors (through the real drivers on the
# emulated bus), the gestures, the console commands and the session's steps.
quad_gtest(calibration_test SOURCES calibration_test.cpp fits_test.cpp
  LIBS calibration imu quad_devices hal Eigen3::Eigen)
if(TARGET calibration_test)
  target_include_directories(calibration_test PRIVATE ../imu)
endif()
