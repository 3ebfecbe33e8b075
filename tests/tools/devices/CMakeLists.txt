# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(devices_test SOURCES devices_test.cpp LIBS quad_devices hal)
