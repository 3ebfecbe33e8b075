# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(gps_test SOURCES nmea_test.cpp nmea_receivers_test.cpp geodesy_test.cpp LIBS gps)

# gpsd's decoding of real captures: the data is copied into the repository (testdata/README.md).
quad_gtest(gps_reference_test SOURCES gpsd_reference_test.cpp LIBS gps nlohmann_json::nlohmann_json)
target_compile_definitions(gps_reference_test PRIVATE QUAD_GPS_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/testdata")

# Corrupt, truncated and random streams (seeded with pieces of the captures): no crash, hang or
# UB, and no value from a sentence an independent checksum model rejects (see nmea_fuzz.cpp).
#
quad_fuzz(nmea_fuzz
  SOURCES nmea_fuzz.cpp ${PROJECT_SOURCE_DIR}/libs/gps/nmea.cpp ${PROJECT_SOURCE_DIR}/libs/gps/geodesy.cpp
          ${PROJECT_SOURCE_DIR}/libs/gps/fix_check.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/libs/gps
  SECONDS 12
  CORPUS fuzz_corpus)
