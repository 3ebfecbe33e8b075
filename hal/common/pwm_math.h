// SPDX-License-Identifier: BSD-3-Clause
// pwm_math.h - frame and pulse arithmetic for the ESC outputs (fast PWM, TOP = ICRn, clk/8).
#pragma once

#include <stdint.h>

#include "hal/esc_pwm.h"

namespace hal {
namespace detail {

constexpr uint32_t kPwmTickHz = 2000000UL;

constexpr bool frame_hz_valid(uint16_t frame_hz) {
  return frame_hz >= esc::kMinFrameHz && frame_hz <= esc::kMaxFrameHz;
}
// ICRn for a frame rate: the counter runs 0..TOP, so the frame is TOP + 1 ticks.
constexpr uint16_t frame_top(uint16_t frame_hz) { return (uint16_t)(kPwmTickHz / frame_hz - 1); }

constexpr uint16_t clamp_pulse_ticks(uint16_t ticks) {
  return ticks < esc::kMinPulseUs * esc::kTicksPerUs   ? esc::kMinPulseUs * esc::kTicksPerUs
         : ticks > esc::kMaxPulseUs * esc::kTicksPerUs ? esc::kMaxPulseUs * esc::kTicksPerUs
                                                       : ticks;
}
// Non-inverting fast PWM holds the pin high for OCR + 1 ticks.
constexpr uint16_t pulse_to_ocr(uint16_t ticks) { return (uint16_t)(clamp_pulse_ticks(ticks) - 1); }

static_assert(frame_top(esc::kMaxFrameHz) + 1 > esc::kMaxPulseUs * esc::kTicksPerUs,
              "the fastest frame must still be longer than the longest pulse");
static_assert(kPwmTickHz / esc::kMinFrameHz - 1 <= 0xFFFFu, "the slowest frame must fit in 16 bits");

}  // namespace detail
}  // namespace hal
