# SPDX-License-Identifier: BSD-3-Clause
quad_library(airframe DEPENDS quad_types)
