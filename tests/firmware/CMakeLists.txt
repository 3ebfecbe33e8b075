# SPDX-License-Identifier: BSD-3-Clause
# Firmware build checks that need the AVR toolchain: they configure a nested AVR build of this
# tree, as a user would, and run its real targets.
add_test(NAME firmware.flash_target_runs_avrdude_as_documented
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/nested
          -DCHECK=flash -DRAM_BUDGET=${QUAD_RAM_BUDGET_DEFAULT} -DFLASH_BUDGET=${QUAD_FLASH_BUDGET_DEFAULT} -P ${CMAKE_CURRENT_SOURCE_DIR}/firmware_build_test.cmake)
add_test(NAME firmware.size_budget_fails_the_build
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/nested
          -DCHECK=budget -DRAM_BUDGET=${QUAD_RAM_BUDGET_DEFAULT} -DFLASH_BUDGET=${QUAD_FLASH_BUDGET_DEFAULT} -P ${CMAKE_CURRENT_SOURCE_DIR}/firmware_build_test.cmake)
# Both use the same nested build tree.
set_tests_properties(firmware.flash_target_runs_avrdude_as_documented firmware.size_budget_fails_the_build
  PROPERTIES RESOURCE_LOCK nested_avr_build TIMEOUT 600 LABELS nested)

# The firmware's bring-up, loop and wiring on the host HAL with the GY-80 chip models.
quad_gtest(firmware_app_test SOURCES firmware_app_test.cpp LIBS firmware_app quad_devices)
quad_gtest(firmware_safety_test SOURCES firmware_safety_test.cpp LIBS firmware_app quad_devices)
quad_gtest(firmware_telemetry_test SOURCES firmware_telemetry_test.cpp LIBS firmware_app quad_devices)
target_include_directories(firmware_telemetry_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/telemetry)
quad_gtest(firmware_calibration_test SOURCES firmware_calibration_test.cpp LIBS firmware_app quad_devices)
# The invariants next to the configuration: a config.h that breaks one does not compile.
get_directory_property(_board_defs COMPILE_DEFINITIONS)
string(REPLACE ";" "|" _board_defs "${_board_defs}")
add_test(NAME firmware.config_invariants_stop_the_build
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/config_invariants
          -DCXX=${CMAKE_CXX_COMPILER} "-DBOARD_DEFS=${_board_defs}" -P ${CMAKE_CURRENT_SOURCE_DIR}/config_invariants_test.cmake)
set_tests_properties(firmware.config_invariants_stop_the_build PROPERTIES LABELS nested)

# The chirp flown on the 6-DOF model with the SD card model attached; the log taken off the
# card image (mtools) through quad-log and quad-sysid, as after a real flight.
find_program(QUAD_MKFS_VFAT_FW mkfs.vfat PATHS /usr/sbin /sbin REQUIRED)
find_program(QUAD_FSCK_VFAT_FW fsck.vfat PATHS /usr/sbin /sbin REQUIRED)
find_program(QUAD_MCOPY_FW mcopy REQUIRED)
find_program(QUAD_MDEL_FW mdel REQUIRED)
quad_gtest(firmware_log_test SOURCES firmware_log_test.cpp ../logger/card_image.cpp
  LIBS firmware_app quad_devices quad_model nlohmann_json::nlohmann_json)
if(TARGET firmware_log_test)
  target_compile_features(firmware_log_test PRIVATE cxx_std_17)
  target_include_directories(firmware_log_test PRIVATE ../logger)
  target_compile_definitions(firmware_log_test PRIVATE
    QUAD_MKFS_VFAT="${QUAD_MKFS_VFAT_FW}" QUAD_FSCK_VFAT="${QUAD_FSCK_VFAT_FW}"
    QUAD_MCOPY="${QUAD_MCOPY_FW}" QUAD_MDEL="${QUAD_MDEL_FW}"
    QUAD_LOG_BIN="$<TARGET_FILE:quad-log>" QUAD_SYSID_BIN="$<TARGET_FILE:quad-sysid>")
  add_dependencies(firmware_log_test quad-log quad-sysid)
endif()
