# SPDX-License-Identifier: BSD-3-Clause
quad_host_library(quad_plot SOURCES plot.cpp)
