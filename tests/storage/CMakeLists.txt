# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(storage_test SOURCES storage_test.cpp LIBS storage hal)
