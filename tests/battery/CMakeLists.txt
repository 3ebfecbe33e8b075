# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(battery_test SOURCES battery_test.cpp LIBS battery)
