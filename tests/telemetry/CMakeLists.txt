quad_gtest(telemetry_test SOURCES telemetry_test.cpp LIBS telemetry)
