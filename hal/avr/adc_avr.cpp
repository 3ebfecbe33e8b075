// SPDX-License-Identifier: BSD-3-Clause
#include <avr/io.h>

#include "hal/adc.h"

namespace hal {
namespace adc {
namespace {
bool g_started = false;
}  // namespace

void init() {
  ADMUX = _BV(REFS0);                                         // AVcc reference, right-adjusted
  ADCSRA = _BV(ADEN) | _BV(ADPS2) | _BV(ADPS1) | _BV(ADPS0);  // enabled, clock / 128
  g_started = false;
}

void start(uint8_t channel) {
  channel &= 0x0F;
  if (channel < 8) {
    DIDR0 |= (uint8_t)(1u << channel);
    ADCSRB &= (uint8_t)~_BV(MUX5);
  } else {
    DIDR2 |= (uint8_t)(1u << (channel - 8));
    ADCSRB |= _BV(MUX5);
  }
  ADMUX = (uint8_t)(_BV(REFS0) | (channel & 7));
  ADCSRA |= _BV(ADSC);
  g_started = true;
}

bool read(uint16_t& counts) {
  if (!g_started || (ADCSRA & _BV(ADSC))) return false;
  counts = ADC;  // ADCL then ADCH, as the datasheet requires
  g_started = false;
  return true;
}

}  // namespace adc
}  // namespace hal
