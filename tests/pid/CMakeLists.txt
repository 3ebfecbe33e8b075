# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(pid_test SOURCES pid_test.cpp pid_equivalence_test.cpp LIBS pid)
