# SPDX-License-Identifier: BSD-3-Clause
quad_library(programme SOURCES programme.cpp DEPENDS chirp)
