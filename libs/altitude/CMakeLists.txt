quad_library(altitude SOURCES altitude.cpp DEPENDS quad_types)
