# SPDX-License-Identifier: BSD-3-Clause
quad_library(stick_mapping SOURCES stick_mapping.cpp DEPENDS quad_types)
