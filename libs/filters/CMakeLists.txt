# SPDX-License-Identifier: BSD-3-Clause
quad_library(filters SOURCES filters.cpp DEPENDS quad_types m)
