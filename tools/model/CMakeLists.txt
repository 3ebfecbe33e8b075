# SPDX-License-Identifier: BSD-3-Clause
# The quadcopter model: 6-DOF nonlinear model, trim, linearization, LQR (quad_model), and the
# quad-model CLI on top of it.
quad_host_library(quad_model
  SOURCES params.cpp model.cpp linear.cpp riccati.cpp paper.cpp closed_loop.cpp attitude_lqr.cpp
  LIBS quad_types Eigen3::Eigen quad_cli_io)
# Where the parameter sets live, so `--params default` / `--params paper-literal` work from
# any directory.
target_compile_definitions(quad_model PUBLIC QUAD_MODEL_PARAMS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/params")

# libs/control's own laws and libs/mixer bound to the closed-loop callables (not copies of them).
quad_host_library(quad_model_laws SOURCES laws.cpp predict.cpp LIBS quad_model control_all_laws mixer attitude)

quad_tool(quad-model SOURCES main.cpp closed_loop_cmd.cpp predict_cmd.cpp
  LIBS quad_model quad_model_laws quad_sysid chirp quad_plot quad_cli_io nlohmann_json::nlohmann_json CLI11::CLI11)
