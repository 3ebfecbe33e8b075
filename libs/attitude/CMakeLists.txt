# SPDX-License-Identifier: BSD-3-Clause
quad_library(attitude SOURCES attitude.cpp DEPENDS quad_types m)
