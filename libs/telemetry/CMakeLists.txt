quad_library(telemetry SOURCES framing.cpp messages.cpp DEPENDS hal_headers)
