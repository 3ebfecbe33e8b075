# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(safety_test SOURCES safety_test.cpp LIBS safety)
