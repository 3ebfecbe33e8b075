# SPDX-License-Identifier: BSD-3-Clause
quad_library(textfmt SOURCES textfmt.cpp)
