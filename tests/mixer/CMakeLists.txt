# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(mixer_test SOURCES mixer_test.cpp LIBS mixer)
