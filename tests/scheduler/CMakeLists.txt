# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(scheduler_test SOURCES scheduler_test.cpp LIBS scheduler)
