// hal_avr_internal.h - what the AVR implementation files share with each other.
#pragma once

#include <stdint.h>

namespace hal {
namespace detail {
// The time base read from inside an ISR (interrupts already off).
uint32_t now_ticks_irqs_off();
// Timer5 overflows counted by TIMER5_OVF_vect (clock_avr.cpp); the receiver ISR stores its low half.
extern volatile uint32_t g_timer5_overflows;
}  // namespace detail
}  // namespace hal
