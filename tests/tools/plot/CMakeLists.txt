# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(plot_test SOURCES plot_test.cpp LIBS quad_plot)
