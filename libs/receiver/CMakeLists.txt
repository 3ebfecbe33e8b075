# SPDX-License-Identifier: BSD-3-Clause
quad_library(receiver SOURCES receiver.cpp DEPENDS quad_types hal_headers)
