# SPDX-License-Identifier: BSD-3-Clause
# Every law against the contract of control_law.h (the list of laws is generated).
quad_gtest(control_law_conformance_test SOURCES law_conformance_test.cpp LIBS control_all_laws)
quad_gtest(cascade_pid_test SOURCES cascade_pid_test.cpp LIBS control law_cascade_pid airframe)
quad_gtest(state_feedback_test SOURCES state_feedback_test.cpp LIBS law_state_feedback)
# The done-when test: the laws flown through the mixer on a rigid-body plant (prints settling times).
quad_gtest(closed_loop_test SOURCES closed_loop_test.cpp rigid_body_plant.cpp LIBS control_all_laws mixer airframe)
# A law added exactly as libs/control/README.md's worked example says reaches every consumer (the
# firmware and its host test, these tests, quad-model closedloop, the AVR bench) with no other
# edit: nested host and AVR builds of a scratch copy of the tree with the example's folder added.
add_test(NAME control.new_law_plugs_into_every_tool
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/new_law
          -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -P ${CMAKE_CURRENT_SOURCE_DIR}/new_law_test.cmake)
set_tests_properties(control.new_law_plugs_into_every_tool PROPERTIES TIMEOUT 1500 LABELS nested)
