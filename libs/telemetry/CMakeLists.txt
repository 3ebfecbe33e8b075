# SPDX-License-Identifier: BSD-3-Clause
quad_library(telemetry SOURCES framing.cpp messages.cpp mission.cpp streams.cpp ground.cpp DEPENDS quad_types hal_headers)
