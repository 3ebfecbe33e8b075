# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(nav_test SOURCES kalman_test.cpp navigator_test.cpp LIBS nav Eigen3::Eigen)
