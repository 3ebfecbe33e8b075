// SPDX-License-Identifier: BSD-3-Clause
// esc_pwm.h - four ESC outputs as hardware PWM: Arduino pins 3 (PE5/OC3C), 5 (PE3/OC3A),
// 6 (PH3/OC4A) and 7 (PH4/OC4B); Timer3 and Timer4 in fast PWM, TOP in ICRn, clk/8.
//
// Fast PWM rather than phase-correct: the pulse starts at the frame start either way, and the
// compare registers are double-buffered to the frame boundary, so a new pulse never cuts one
// short. (It is also the mode simavr 1.6 implements.)
#pragma once

#include <stdint.h>

namespace hal {
namespace esc {

constexpr uint8_t kOutputCount = 4;  // channel 0..3 = pins 3, 5, 6, 7
constexpr uint16_t kMinFrameHz = 50;
constexpr uint16_t kMaxFrameHz = 490;  // the frame must stay longer than a 2000 us pulse
constexpr uint16_t kMinPulseUs = 1000;
constexpr uint16_t kMaxPulseUs = 2000;
constexpr uint16_t kTicksPerUs = 2;  // 0.5 us resolution

// Starts all four outputs at frame_hz with kMinPulseUs (motors stopped). False, and nothing
// started, if frame_hz is outside [kMinFrameHz, kMaxFrameHz].
bool init(uint16_t frame_hz);
// Pulse widths in 0.5 us ticks, each clamped to [kMinPulseUs, kMaxPulseUs]; they take effect at
// the next frame start.
void write_ticks(const uint16_t pulse_ticks[kOutputCount]);
void write_us(const uint16_t pulse_us[kOutputCount]);
// The pulse currently programmed on a channel, in 0.5 us ticks (0 before init).
uint16_t pulse_ticks(uint8_t channel);
uint16_t frame_hz();

}  // namespace esc
}  // namespace hal
