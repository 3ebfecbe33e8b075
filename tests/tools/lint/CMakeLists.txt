# SPDX-License-Identifier: BSD-3-Clause
# The CI checks of tools/format, tools/tidy and tools/license-headers can fail: each runs on a
# scratch file with a known fault (expects exit 1 naming the fault) and on a clean one (expects 0).
foreach(_kind format tidy license)
  add_test(NAME lint.${_kind}_check_fails_on_a_bad_file
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lint_check_test.sh ${_kind} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/${_kind})
  set_tests_properties(lint.${_kind}_check_fails_on_a_bad_file PROPERTIES LABELS "lint" TIMEOUT 120)
endforeach()
