quad_library(telemetry SOURCES framing.cpp messages.cpp mission.cpp streams.cpp DEPENDS quad_types hal_headers)
