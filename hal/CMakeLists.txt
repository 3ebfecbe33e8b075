# SPDX-License-Identifier: BSD-3-Clause
# The HAL: public headers in include/hal, shared logic in common, one implementation per build.
add_library(hal_headers INTERFACE)
target_include_directories(hal_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

if(QUAD_TARGET_AVR)
  add_library(hal STATIC
    common/hal_common.cpp
    avr/adc_avr.cpp avr/clock_avr.cpp avr/eeprom_avr.cpp avr/esc_pwm_avr.cpp avr/gpio_avr.cpp avr/i2c_avr.cpp
    avr/pulse_capture_avr.cpp avr/spi_avr.cpp avr/system_avr.cpp avr/uart_avr.cpp)
else()
  add_library(hal STATIC
    common/hal_common.cpp
    host/clock_host.cpp host/i2c_host.cpp host/misc_host.cpp host/uart_host.cpp)
  # The fakes' control API (hal/host/fake_hal.h, i2c_device.h) is for tests and host tools.
  target_include_directories(hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/host)
endif()
target_include_directories(hal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(hal PUBLIC hal_headers)
target_compile_options(hal PRIVATE ${QUAD_TARGET_WARNINGS})
add_library(quad::hal ALIAS hal)

# hal/common headers are also what the HAL's own tests exercise directly.
add_library(hal_common_headers INTERFACE)
target_include_directories(hal_common_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(hal_common_headers INTERFACE hal_headers)
