# SPDX-License-Identifier: BSD-3-Clause
quad_control_law(cascade_pid CLASS control::CascadePid HEADER cascade_pid.h SOURCES cascade_pid.cpp DEPENDS pid)
