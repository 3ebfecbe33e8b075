# SPDX-License-Identifier: BSD-3-Clause
# quad-sitl: the firmware image in simavr against the 6-DOF model (docs/simulator.md).
quad_host_library(quad_sitl SOURCES scenario.cpp nmea_out.cpp simulation.cpp
  LIBS quad_avrsim quad_avrsim_bus quad_devices quad_model airframe calibration storage hal ${QUAD_LIBELF} nlohmann_json::nlohmann_json)
quad_tool(quad-sitl SOURCES main.cpp LIBS quad_sitl quad_board_mode quad_plot quad_cli_io CLI11::CLI11)
