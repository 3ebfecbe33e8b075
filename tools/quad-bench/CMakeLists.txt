# SPDX-License-Identifier: BSD-3-Clause
quad_tool(quad-bench SOURCES main.cpp
  LIBS quad_avrsim quad_avrsim_bus quad_cli_io ${QUAD_LIBELF} CLI11::CLI11 nlohmann_json::nlohmann_json)
