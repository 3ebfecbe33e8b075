# SPDX-License-Identifier: BSD-3-Clause
# The shared edges of every quad-* tool (cli_io.h): inputs opened with clear errors, outputs
# written all-or-nothing, one-line errors, the exit-code convention.
quad_host_library(quad_cli_io SOURCES cli_io.cpp LIBS CLI11::CLI11)
