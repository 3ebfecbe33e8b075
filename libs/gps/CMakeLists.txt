# SPDX-License-Identifier: BSD-3-Clause
quad_library(gps SOURCES nmea.cpp geodesy.cpp fix_check.cpp)
