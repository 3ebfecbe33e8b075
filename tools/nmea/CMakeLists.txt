# SPDX-License-Identifier: BSD-3-Clause
# quad-nmea: an NMEA stream through the flight parser, out as JSON lines (see main.cpp).
quad_tool(quad-nmea SOURCES main.cpp LIBS gps quad_plot quad_cli_io nlohmann_json::nlohmann_json CLI11::CLI11)
