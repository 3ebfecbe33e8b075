// SPDX-License-Identifier: BSD-3-Clause
#include <avr/io.h>
#include <util/atomic.h>

#include "hal/esc_pwm.h"
#include "pwm_math.h"

namespace hal {
namespace esc {
namespace {
uint16_t g_frame_hz = 0;
uint16_t g_pulse[kOutputCount] = {0, 0, 0, 0};

void set_ocr(uint8_t channel, uint16_t ocr) {
  // 16-bit registers go through the timer's TEMP byte: no ISR may touch Timer3/4 meanwhile.
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    switch (channel) {
      case 0: OCR3C = ocr; break;  // pin 3, PE5
      case 1: OCR3A = ocr; break;  // pin 5, PE3
      case 2: OCR4A = ocr; break;  // pin 6, PH3
      case 3: OCR4B = ocr; break;  // pin 7, PH4
      default: break;
    }
  }
}
}  // namespace

bool init(uint16_t frame_hz) {
  if (!detail::frame_hz_valid(frame_hz)) return false;
  uint16_t top = detail::frame_top(frame_hz);
  uint16_t ocr = detail::pulse_to_ocr(kMinPulseUs * kTicksPerUs);
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    // Mode 14: fast PWM, TOP = ICRn; non-inverting outputs; clk/8.
    TCCR3B = 0;
    TCCR4B = 0;
    TCNT3 = 0;
    TCNT4 = 0;
    ICR3 = top;
    ICR4 = top;
    OCR3A = ocr;
    OCR3C = ocr;
    OCR4A = ocr;
    OCR4B = ocr;
    TCCR3A = (1 << COM3A1) | (1 << COM3C1) | (1 << WGM31);
    TCCR4A = (1 << COM4A1) | (1 << COM4B1) | (1 << WGM41);
    DDRE |= (1 << PE3) | (1 << PE5);
    DDRH |= (1 << PH3) | (1 << PH4);
    TCCR3B = (1 << WGM33) | (1 << WGM32) | (1 << CS31);
    TCCR4B = (1 << WGM43) | (1 << WGM42) | (1 << CS41);
  }
  for (uint8_t i = 0; i < kOutputCount; ++i) g_pulse[i] = (uint16_t)(ocr + 1);
  g_frame_hz = frame_hz;
  return true;
}

void write_ticks(const uint16_t pulse_ticks_in[kOutputCount]) {
  if (!g_frame_hz) return;
  for (uint8_t i = 0; i < kOutputCount; ++i) {
    uint16_t ocr = detail::pulse_to_ocr(pulse_ticks_in[i]);
    g_pulse[i] = (uint16_t)(ocr + 1);
    set_ocr(i, ocr);
  }
}

uint16_t pulse_ticks(uint8_t channel) { return channel < kOutputCount ? g_pulse[channel] : 0; }
uint16_t frame_hz() { return g_frame_hz; }

}  // namespace esc
}  // namespace hal
