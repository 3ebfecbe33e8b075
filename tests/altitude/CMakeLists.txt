# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(altitude_test SOURCES altitude_test.cpp LIBS altitude)
