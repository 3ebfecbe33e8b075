# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(filters_test SOURCES filters_test.cpp LIBS filters)
