# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(stick_mapping_test SOURCES stick_mapping_test.cpp LIBS stick_mapping)
