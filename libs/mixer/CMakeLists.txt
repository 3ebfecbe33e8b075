# SPDX-License-Identifier: BSD-3-Clause
quad_library(mixer SOURCES mixer.cpp DEPENDS quad_types airframe)
