# SPDX-License-Identifier: BSD-3-Clause
quad_library(chirp SOURCES chirp.cpp DEPENDS quad_types)
