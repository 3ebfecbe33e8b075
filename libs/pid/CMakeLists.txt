# SPDX-License-Identifier: BSD-3-Clause
quad_library(pid SOURCES pid.cpp)
