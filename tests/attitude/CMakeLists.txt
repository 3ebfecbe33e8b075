# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(attitude_test SOURCES attitude_test.cpp LIBS attitude)
