quad_library(telemetry SOURCES framing.cpp messages.cpp streams.cpp DEPENDS hal_headers)
