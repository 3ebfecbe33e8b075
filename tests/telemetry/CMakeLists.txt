# SPDX-License-Identifier: BSD-3-Clause
quad_gtest(telemetry_test SOURCES telemetry_test.cpp streams_test.cpp LIBS telemetry)

# Random, corrupted and torn streams seeded with real frames (fuzz_corpus/): no crash, hang or
# UB, and no frame handed out that an independent CRC over the fed bytes rejects.
quad_fuzz(mavlink_parser_fuzz
  SOURCES parser_fuzz.cpp ${PROJECT_SOURCE_DIR}/libs/telemetry/framing.cpp
          ${PROJECT_SOURCE_DIR}/libs/telemetry/messages.cpp ${PROJECT_SOURCE_DIR}/libs/telemetry/mission.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/libs/telemetry ${PROJECT_SOURCE_DIR}/libs/types ${PROJECT_SOURCE_DIR}/hal/include
  SECONDS 12
  CORPUS fuzz_corpus)

# The cross-check against node-mavlink (an independent implementation; node/crosscheck.js says
# what it checks). node and the npm packages are test-only dependencies that tools/install-deps
# installs; without them the test is reported as skipped, never as passed.
if(NOT QUAD_TARGET_AVR)
  add_executable(telemetry_crosscheck crosscheck.cpp)
  target_compile_features(telemetry_crosscheck PRIVATE cxx_std_17)
  target_compile_options(telemetry_crosscheck PRIVATE ${QUAD_WARNINGS})
  target_link_libraries(telemetry_crosscheck PRIVATE telemetry nlohmann_json::nlohmann_json)
  find_program(QUAD_NODE NAMES node nodejs)
  set(_node_dir ${CMAKE_CURRENT_SOURCE_DIR}/node)
  if(QUAD_NODE)
    add_test(NAME telemetry.crosscheck_node_mavlink
      COMMAND ${QUAD_NODE} ${_node_dir}/crosscheck.js $<TARGET_FILE:telemetry_crosscheck>
              ${CMAKE_CURRENT_BINARY_DIR}/crosscheck)
  else()
    add_test(NAME telemetry.crosscheck_node_mavlink
      COMMAND sh -c "echo 'SKIP: node not found (tools/install-deps installs nodejs and npm)'; exit 77")
  endif()
  set_tests_properties(telemetry.crosscheck_node_mavlink PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
endif()

# The link end to end: the AVR image in quad-sitl, USART1 bridged to UDP, node-mavlink listening.
if(NOT QUAD_TARGET_AVR)
  set(_elf "${CMAKE_BINARY_DIR}/../avr/firmware/quadfc.elf")
  if(QUAD_NODE)
    add_test(NAME telemetry.sitl_link_node_mavlink
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sitl_link_check.sh $<TARGET_FILE:quad-sitl> ${_elf}
              ${PROJECT_SOURCE_DIR}/tests/tools/sitl/scenarios/hover.txt ${QUAD_NODE})
  else()
    add_test(NAME telemetry.sitl_link_node_mavlink
      COMMAND sh -c "echo 'SKIP: node not found (tools/install-deps installs nodejs and npm)'; exit 77")
  endif()
  set_tests_properties(telemetry.sitl_link_node_mavlink PROPERTIES LABELS "sitl" SKIP_RETURN_CODE 77 TIMEOUT 60)
endif()
