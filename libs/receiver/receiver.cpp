// SPDX-License-Identifier: BSD-3-Clause
#include "receiver.h"

#include "hal/clock.h"

namespace receiver {
namespace {
constexpr uint32_t kTicksPerMs = 2000;
constexpr uint8_t kStickMask = 0x0F;  // throttle, roll, pitch, yaw
}  // namespace

Switch::Event Switch::update(uint16_t pulse_us, bool fresh) {
  if (!fresh) return Event::kNone;
  Position seen = pulse_us <= low_us_ ? Position::kOff : pulse_us >= high_us_ ? Position::kOn : Position::kUnknown;
  last_seen_ = seen;
  if (seen == Position::kUnknown || seen == position_) {  // dead band or no change: start over
    agree_ = 0;
    return Event::kNone;
  }
  if (seen != candidate_) {
    candidate_ = seen;
    agree_ = 0;
  }
  if (++agree_ < debounce_frames_) return Event::kNone;
  agree_ = 0;
  const Position before = position_;
  position_ = seen;
  if (seen == Position::kOff) {
    seen_off_ = true;
    return before == Position::kOn ? Event::kOff : Event::kNone;
  }
  return seen_off_ ? Event::kOn : Event::kNone;
}

Switch::Event Switch::update(uint16_t pulse_us, bool fresh, bool alive) {
  if (alive) return update(pulse_us, fresh);
  const bool was_on = on();
  forget();
  return was_on ? Event::kOff : Event::kNone;
}

void Switch::forget() {
  position_ = candidate_ = last_seen_ = Position::kUnknown;
  agree_ = 0;
  seen_off_ = false;  // back on a channel that was lost: it must be seen off again
}

KillSwitchOutput KillSwitch::update(uint16_t pulse_us, bool fresh, bool channel_ok, bool link_ok) {
  KillSwitchOutput out = {false, channel_ok, false};
  if (!channel_ok) {
    switch_.forget();
    off_seen_with_link_ = false;
    return out;
  }
  const Switch::Event e = switch_.update(pulse_us, fresh);
  out.kill = switch_.off();
  if (!link_ok) {
    off_seen_with_link_ = false;
  } else if (switch_.off_now()) {
    off_seen_with_link_ = true;
  } else if (e == Switch::Event::kOn && off_seen_with_link_) {
    out.arm_request = true;
    off_seen_with_link_ = false;
  }
  return out;
}

void Receiver::update(const hal::pulse_capture::Snapshot& s, uint32_t now_ticks) {
  pulses_.fresh = 0;
  const uint32_t hold_ticks = (uint32_t)config_.hold_ms * kTicksPerMs;
  for (uint8_t ch = 0; ch < quad::kReceiverChannels; ++ch) {
    uint8_t bit = (uint8_t)(1u << ch);
    if (s.pulse_count[ch] != last_count_[ch]) {
      last_count_[ch] = s.pulse_count[ch];
      uint16_t us = (uint16_t)((s.width_ticks[ch] + hal::clock::kTicksPerUs / 2) / hal::clock::kTicksPerUs);
      // A pulse older than the hold (captured before we started looking) says nothing now.
      bool current = (uint32_t)(now_ticks - s.fall_ticks[ch]) <= hold_ticks;
      const bool in_range = us >= config_.min_valid_us && us <= config_.max_valid_us;
      // The receiver's own failsafe value, not the pilot's throttle: never used as a stick.
      const bool receiver_failsafe = ch == kThrottle && in_range && us < config_.throttle_failsafe_us;
      if (ch == kThrottle && current && in_range) {
        if (!receiver_failsafe) {
          low_throttle_frames_ = 0;
        } else if (low_throttle_frames_ < 0xFF) {
          ++low_throttle_frames_;
        }
      }
      if (current && in_range && !receiver_failsafe) {
        pulses_.pulse_us[ch] = us;
        pulses_.fresh |= bit;
        pulses_.t_us = s.fall_ticks[ch] >> 1;
        last_good_ticks_[ch] = s.fall_ticks[ch];
        ever_good_ |= bit;
      } else if (current && !receiver_failsafe && rejected_ != 0xFFFF) {
        ++rejected_;
      }
    }
    if (pulses_.fresh & bit) valid_ |= bit;
    // valid_ is cleared once and needs a new good pulse to be set again, so the age compare
    // never sees a difference old enough to wrap (2^32 ticks = 35.8 min).
    if ((valid_ & bit) && (uint32_t)(now_ticks - last_good_ticks_[ch]) > hold_ticks) {
      valid_ &= (uint8_t)~bit;
    }
    if (!(valid_ & bit)) {
      if ((ever_good_ & bit) && config_.failsafe_us[ch]) pulses_.pulse_us[ch] = config_.failsafe_us[ch];
    }
  }

  // The link is up while every stick channel had a good pulse within link_timeout_ms.
  const uint32_t timeout_ticks = (uint32_t)config_.link_timeout_ms * kTicksPerMs;
  alive_ = 0;
  for (uint8_t ch = 0; ch < quad::kReceiverChannels; ++ch) {
    uint8_t bit = (uint8_t)(1u << ch);
    if ((valid_ & bit) && (uint32_t)(now_ticks - last_good_ticks_[ch]) <= timeout_ticks) alive_ |= bit;
  }
  throttle_failsafe_ = config_.throttle_failsafe_us && low_throttle_frames_ >= config_.throttle_failsafe_frames;
  const bool sticks_alive = (alive_ & kStickMask) == kStickMask && !throttle_failsafe_;
  if (sticks_alive) {
    link_ = Link::kOk;
  } else if (link_ == Link::kOk) {
    link_ = Link::kLost;
    if (link_losses_ != 0xFFFF) ++link_losses_;
  }
}

}  // namespace receiver
