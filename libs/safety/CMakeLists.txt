# SPDX-License-Identifier: BSD-3-Clause
quad_library(safety SOURCES safety.cpp DEPENDS quad_types hal_headers)
