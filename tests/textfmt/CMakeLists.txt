# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(textfmt_test SOURCES textfmt_test.cpp LIBS textfmt)
