# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(receiver_test SOURCES receiver_test.cpp LIBS receiver)
