quad_gtest(altitude_test SOURCES altitude_test.cpp LIBS altitude)
