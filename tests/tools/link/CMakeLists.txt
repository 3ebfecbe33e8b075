# SPDX-License-Identifier: BSD-3-Clause
# quad-link (tools/link): the ground parser, statistics, mission files, the ground station against a
# fake craft that loses and repeats messages, the bridge over a pty pair and UDP loopback, the
# command line end to end.
quad_gtest(link_test SOURCES link_test.cpp LIBS quad_link quad_cli_io)
if(NOT QUAD_TARGET_AVR)
  add_dependencies(link_test quad-link)
  target_compile_definitions(link_test PRIVATE QUAD_LINK_BIN="$<TARGET_FILE:quad-link>")
  target_compile_features(link_test PRIVATE cxx_std_17)

  add_test(NAME tools.version.quad-link COMMAND quad-link --version)
  set_tests_properties(tools.version.quad-link PROPERTIES
    PASS_REGULAR_EXPRESSION "^quad-link ${PROJECT_VERSION}(\\+[0-9a-f]+(-dirty)?)?\n$")
endif()

# The firmware image in quad-sitl, USART1 on UDP: watch straight on it, and through the bridge.
if(NOT QUAD_TARGET_AVR)
  add_test(NAME link.sitl_watch_and_bridge
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sitl_watch_check.sh $<TARGET_FILE:quad-sitl> $<TARGET_FILE:quad-link>
            "${CMAKE_BINARY_DIR}/../avr/firmware/quadfc.elf" ${PROJECT_SOURCE_DIR}/tests/tools/sitl/scenarios/hover.txt)
  set_tests_properties(link.sitl_watch_and_bridge PROPERTIES LABELS "sitl" TIMEOUT 90)
endif()

# The ground station's side of libs/telemetry (ground.h) against node-mavlink, the independent
# implementation tests/telemetry uses (tests/telemetry/node/ground_crosscheck.js says what).
if(NOT QUAD_TARGET_AVR)
  add_executable(ground_crosscheck ground_crosscheck.cpp)
  target_compile_features(ground_crosscheck PRIVATE cxx_std_17)
  target_compile_options(ground_crosscheck PRIVATE ${QUAD_WARNINGS})
  target_link_libraries(ground_crosscheck PRIVATE telemetry nlohmann_json::nlohmann_json)
  target_include_directories(ground_crosscheck PRIVATE ${PROJECT_SOURCE_DIR}/tests/telemetry)
  find_program(QUAD_NODE NAMES node nodejs)
  if(QUAD_NODE)
    add_test(NAME link.crosscheck_node_mavlink
      COMMAND ${QUAD_NODE} ${PROJECT_SOURCE_DIR}/tests/telemetry/node/ground_crosscheck.js
              $<TARGET_FILE:ground_crosscheck> ${CMAKE_CURRENT_BINARY_DIR}/crosscheck)
  else()
    add_test(NAME link.crosscheck_node_mavlink
      COMMAND sh -c "echo 'SKIP: node not found (tools/install-deps installs nodejs and npm)'; exit 77")
  endif()
  set_tests_properties(link.crosscheck_node_mavlink PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
endif()
