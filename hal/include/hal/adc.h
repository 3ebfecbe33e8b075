// SPDX-License-Identifier: BSD-3-Clause
// adc.h - the ATmega2560's 10-bit ADC, one conversion at a time, never waited for: start() a
// channel, and a later read() (the next task run) takes the result. AVcc (5 V on the Mega) is the
// reference; the ADC clock is 16 MHz / 128 = 125 kHz (the datasheet wants 50-200 kHz for full
// resolution), so one conversion takes 13 ADC clocks = 104 us (25 = 200 us for the first).
#pragma once

#include <stdint.h>

namespace hal {
namespace adc {

constexpr uint16_t kFullScaleCounts = 1024;  // V = counts * Vref / 1024
constexpr uint8_t kChannelCount = 16;        // ADC0..ADC15 = Arduino A0..A15 (PF0..PF7, PK0..PK7)

// Enables the ADC with the AVcc reference.
void init();
// Starts a conversion of `channel` (0..15); the pin's digital input buffer is switched off.
void start(uint8_t channel);
// True, with the counts, once the conversion started last has finished (once per start()).
bool read(uint16_t& counts);

}  // namespace adc
}  // namespace hal
