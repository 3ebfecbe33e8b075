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
