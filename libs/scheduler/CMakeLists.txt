# SPDX-License-Identifier: BSD-3-Clause
quad_library(scheduler SOURCES scheduler.cpp DEPENDS hal_headers)
