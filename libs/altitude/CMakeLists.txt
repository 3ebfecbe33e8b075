# SPDX-License-Identifier: BSD-3-Clause
quad_library(altitude SOURCES altitude.cpp DEPENDS quad_types)
