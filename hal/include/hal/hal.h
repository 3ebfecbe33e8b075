// SPDX-License-Identifier: BSD-3-Clause
// hal.h - the hardware abstraction layer: the only code in the tree that touches registers.
//
// Dispatch is static: each header below declares plain functions, and CMake links exactly one
// implementation, hal/avr (avr-libc registers) or hal/host (fakes for tests and tools). Why not
// interfaces with virtual functions: avr-g++ keeps vtables in SRAM (8 KiB in all), an indirect
// call cannot be inlined and costs a few cycles more on every sensor read, and there is only
// ever one implementation in a given image, so link-time selection buys the same seam for free.
// Logic that is not a register access (ring buffers, the clock's overflow composition, the TWI
// state machine, pulse capture, PWM arithmetic) lives in hal/common and is compiled into both,
// so the host tests run the very code the AVR runs.
#pragma once

#include "hal/adc.h"
#include "hal/clock.h"
#include "hal/eeprom.h"
#include "hal/esc_pwm.h"
#include "hal/gpio.h"
#include "hal/i2c.h"
#include "hal/pulse_capture.h"
#include "hal/spi.h"
#include "hal/system.h"
#include "hal/uart.h"
