# SPDX-License-Identifier: BSD-3-Clause
quad_library(nav SOURCES kalman.cpp navigator.cpp DEPENDS gps quad_types)
