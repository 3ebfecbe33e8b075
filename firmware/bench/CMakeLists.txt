# SPDX-License-Identifier: BSD-3-Clause
# The AVR benchmark image: library code between GPIOR0 markers, run by tools/quad-bench in simavr.
# Not size-gated: it is never flashed, only simulated.
add_executable(quadfc-bench bench_main.cpp bench.cpp cases_core.cpp cases_estimation.cpp
  cases_control.cpp cases_gps.cpp cases_logger.cpp cases_calibration.cpp)
set_target_properties(quadfc-bench PROPERTIES SUFFIX .elf)
target_include_directories(quadfc-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(quadfc-bench PRIVATE ${QUAD_TARGET_WARNINGS})
target_link_libraries(quadfc-bench PRIVATE hal textfmt scheduler chirp receiver safety battery imu filters attitude altitude
  control_all_laws mixer stick_mapping pid gps nav logger storage calibration)
