// SPDX-License-Identifier: BSD-3-Clause
// pulse_capture.h - receiver pulse widths on PK0..PK6 (Arduino A8..A14) by pin-change interrupt
// (PCINT16..22, PCIE2), timestamped with the 0.5 us clock. PK6 is channel 7 (the altitude-hold
// switch, docs/altitude.md); a six-channel receiver leaves it silent.
//
// The ISR only timestamps and stores: on each edge it keeps the rise time, and on a fall the
// high time and the fall time. The reader copies a snapshot atomically and judges validity.
#pragma once

#include <stdint.h>

namespace hal {
namespace pulse_capture {

constexpr uint8_t kChannelCount = 7;
constexpr uint8_t kChannelMask = (uint8_t)((1u << kChannelCount) - 1);  // PK0..PK6

struct Snapshot {
  uint16_t width_ticks[kChannelCount];  // last complete high pulse, 0.5 us ticks (saturating)
  uint32_t fall_ticks[kChannelCount];   // clock::now_ticks() at that pulse's falling edge
  uint8_t pulse_count[kChannelCount];   // completed pulses, wrapping: a changed count = new pulse
  uint8_t pin_levels;                   // PINK & kChannelMask at the last edge
};

// Inputs with pull-ups (a disconnected receiver reads high: no pulses, no garbage), then
// enables the pin-change interrupt on PK0..PK6.
void init();
void read(Snapshot& out);

}  // namespace pulse_capture
}  // namespace hal
