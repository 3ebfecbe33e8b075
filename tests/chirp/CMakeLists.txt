# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(chirp_test SOURCES chirp_test.cpp LIBS chirp)
