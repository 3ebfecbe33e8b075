quad_library(programme SOURCES programme.cpp DEPENDS chirp)
