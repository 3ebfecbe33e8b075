# SPDX-License-Identifier: BSD-3-Clause
quad_library(battery SOURCES battery.cpp DEPENDS quad_types hal_headers)
