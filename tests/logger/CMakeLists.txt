# SPDX-License-Identifier: BSD-3-Clause
# libs/logger against the bus-level SD card model (tools/devices) on images made by dosfstools,
# checked with fsck.vfat and mtools and read back with quad-log's reader.
find_program(QUAD_MKFS_VFAT mkfs.vfat PATHS /usr/sbin /sbin REQUIRED)
find_program(QUAD_FSCK_VFAT fsck.vfat PATHS /usr/sbin /sbin REQUIRED)
find_program(QUAD_MCOPY mcopy REQUIRED)
find_program(QUAD_MDEL mdel REQUIRED)
quad_gtest(logger_test SOURCES sd_card_test.cpp events_test.cpp log_format_test.cpp fat_log_test.cpp fat_volume_test.cpp log_cli_test.cpp card_image.cpp
  LIBS logger quad_devices quad_log_reader hal)
if(TARGET logger_test)
  target_compile_features(logger_test PRIVATE cxx_std_17)
  target_compile_definitions(logger_test PRIVATE
    QUAD_MKFS_VFAT="${QUAD_MKFS_VFAT}" QUAD_FSCK_VFAT="${QUAD_FSCK_VFAT}"
    QUAD_MCOPY="${QUAD_MCOPY}" QUAD_MDEL="${QUAD_MDEL}" QUAD_LOG_BIN="$<TARGET_FILE:quad-log>"
    QUAD_LOGGER_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/testdata")
  add_dependencies(logger_test quad-log)
endif()
