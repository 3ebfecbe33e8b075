# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(programme_test SOURCES programme_test.cpp LIBS programme)
