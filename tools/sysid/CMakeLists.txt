# SPDX-License-Identifier: BSD-3-Clause
quad_host_library(quad_sysid
  SOURCES csv.cpp model.cpp frequency_response.cpp fit.cpp validate.cpp report.cpp
    mimo.cpp mimo_report.cpp state_space.cpp hover_structure.cpp
  LIBS Eigen3::Eigen nlohmann_json::nlohmann_json quad_plot quad_cli_io quad_model)
quad_tool(quad-sysid SOURCES main.cpp flight_report.cpp track_report.cpp LIBS quad_sysid quad_model_laws quad_cli_io CLI11::CLI11)
