// SPDX-License-Identifier: BSD-3-Clause
// pulse_decoder.h - pin-change edges to pulse widths, the body of ISR(PCINT2_vect).
#pragma once

#include <stdint.h>

#include "hal/pulse_capture.h"

namespace hal {
namespace detail {

class PulseDecoder {
 public:
  void reset(uint8_t levels) {
    *this = PulseDecoder();
    levels_ = levels;
  }

  // levels: the seven pin levels now (bit n = PKn); now: 0.5 us ticks. Runs in the ISR, so only
  // the pins that changed are visited and nothing is judged here.
  void on_edge(uint8_t levels, uint32_t now) {
    uint8_t changed = (uint8_t)((levels ^ levels_) & pulse_capture::kChannelMask);
    levels_ = levels;
    for (uint8_t ch = 0; changed; ++ch, changed >>= 1, levels >>= 1) {
      if (!(changed & 1)) continue;
      uint8_t bit = (uint8_t)(1u << ch);
      if (levels & 1) {
        rise_[ch] = now;
        rose_ |= bit;
      } else if (rose_ & bit) {  // a fall without a seen rise (start-up, glitch) is no pulse
        rose_ &= (uint8_t)~bit;
        uint32_t width = now - rise_[ch];
        snap_.width_ticks[ch] = width > 0xFFFFu ? 0xFFFFu : (uint16_t)width;
        snap_.fall_ticks[ch] = now;
        ++snap_.pulse_count[ch];
      }
    }
    snap_.pin_levels = levels_;
  }

  // Edges were lost: forget the rises seen (a fall after a lost edge would pair with the wrong
  // rise) and start from the pin levels now. Completed pulses stay in the snapshot.
  void resync(uint8_t levels) {
    rose_ = 0;
    levels_ = (uint8_t)(levels & pulse_capture::kChannelMask);
    snap_.pin_levels = levels_;
  }

  const pulse_capture::Snapshot& snapshot() const { return snap_; }

 private:
  uint8_t levels_ = 0;
  uint8_t rose_ = 0;  // channels whose rising edge was seen
  uint32_t rise_[pulse_capture::kChannelCount] = {};
  pulse_capture::Snapshot snap_ = {};
};

}  // namespace detail
}  // namespace hal
