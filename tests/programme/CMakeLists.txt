quad_gtest(programme_test SOURCES programme_test.cpp LIBS programme)
