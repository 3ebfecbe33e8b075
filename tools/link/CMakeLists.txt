# SPDX-License-Identifier: BSD-3-Clause
# quad-link: the ground end of the telemetry link (docs/telemetry.md, "quad-link").
quad_host_library(quad_link SOURCES endpoint.cpp view.cpp bridge.cpp gcs.cpp mission_file.cpp
  LIBS telemetry safety quad_cli_io nlohmann_json::nlohmann_json)
quad_tool(quad-link SOURCES main.cpp LIBS quad_link quad_cli_io CLI11::CLI11)
