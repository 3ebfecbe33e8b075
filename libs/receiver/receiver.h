// SPDX-License-Identifier: BSD-3-Clause
// receiver.h - from captured pulse widths to trusted receiver channels: range checks, a short
// hold across bad or missing pulses, per-channel failsafe values, and RC link state.
//
// Numbers follow the flight controllers in ../shared/notes/anchors-style-reliability.md (B1,
// B10): pulses outside 900..2100 us are rejected (MultiWii, ArduPilot), a channel keeps its last
// good value for up to 300 ms and then takes its failsafe value (Betaflight), and the link is
// lost when the four stick channels have had no good pulse for 200 ms (between Betaflight's
// 150 ms and ArduPilot's 500 ms; the AR6255 sends a frame every 22 ms, so that is 9 frames).
// Many receivers signal their own loss by driving throttle below the stick range while still
// sending pulses (ArduPilot's FS_THR_VALUE, default 975 us): a throttle pulse below
// throttle_failsafe_us is not taken as a stick value, and throttle_failsafe_frames of them in a
// row are link loss at once (ArduCopter counts three, FS_COUNTER), without waiting for the
// timeout.
// Pure: the capture snapshot and the time come in as arguments.
#pragma once

#include <stdint.h>

#include "hal/pulse_capture.h"
#include "quad_types.h"

namespace receiver {

enum Channel : uint8_t { kThrottle = 0, kRoll = 1, kPitch = 2, kYaw = 3, kScript = 4, kKill = 5, kAltHold = 6 };

struct Config {
  uint16_t min_valid_us = 900;
  uint16_t max_valid_us = 2100;
  uint16_t hold_ms = 300;
  uint16_t link_timeout_ms = 200;
  uint16_t throttle_failsafe_us = 975;  // 0: off; must lie between min_valid_us and the stick minimum
  uint8_t throttle_failsafe_frames = 3;
  // Value a channel takes once held longer than hold_ms; 0 keeps the last good value (the
  // safety supervisor acts on link loss, so switches need not jump).
  uint16_t failsafe_us[quad::kReceiverChannels] = {1000, 1500, 1500, 1500, 0, 0, 0};
};

enum class Link : uint8_t { kNeverSeen, kOk, kLost };

// A two-position switch channel (channel 5 starts the programmed script, channel 6 is the kill
// switch). It learns its position only from fresh pulses of its own channel (a held or made-up
// value says nothing about where the switch is): at or above high_us is "on", at or below low_us
// is "off" (the band between is hysteresis against a noisy pulse), and a new position counts
// only after `debounce_frames` consecutive fresh pulses agree, so one corrupted frame changes
// nothing. A switch already on when first seen gives no kOn: it must be seen off first, so
// nothing starts by surprise. forget(): the channel is lost, the position unknown again (and it
// must be seen off again).
class Switch {
 public:
  enum class Position : uint8_t { kUnknown, kOff, kOn };
  enum class Event : uint8_t { kNone, kOn, kOff };
  explicit Switch(uint16_t low_us = 1400, uint16_t high_us = 1600, uint8_t debounce_frames = 2)
      : low_us_(low_us), high_us_(high_us), debounce_frames_(debounce_frames) {}
  // fresh: pulse_us is a new good pulse of this channel (receiver::ReceiverPulses::fresh).
  Event update(uint16_t pulse_us, bool fresh);
  // The same, and alive: the channel had a good pulse lately (Receiver::alive_mask()). A silent
  // channel is a switch turned off: the position is forgotten and an "on" switch gives kOff
  // (a script must stop, not keep running on a wire that came off).
  Event update(uint16_t pulse_us, bool fresh, bool alive);
  void forget();
  Position position() const { return position_; }
  bool on() const { return position_ == Position::kOn; }
  bool off() const { return position_ == Position::kOff; }
  // Off, and the newest fresh pulse says so too (not only a debounced past).
  bool off_now() const { return position_ == Position::kOff && last_seen_ == Position::kOff; }

 private:
  uint16_t low_us_, high_us_;
  uint8_t debounce_frames_;
  Position position_ = Position::kUnknown;
  Position candidate_ = Position::kUnknown;
  Position last_seen_ = Position::kUnknown;
  uint8_t agree_ = 0;
  bool seen_off_ = false;
};

// Channel 6 as kill and arm switch (the paper's transmitter has no other): "kill" whenever the
// channel's own pulses are valid and the debounced switch says kill, whatever the sticks do; an
// arm request only for an observed kill -> run change of real pulses while the stick link is up
// and the channel alive (a switch seen in "kill" before the link came up, or while the channel
// was silent, does not count).
struct KillSwitchOutput {
  bool kill;         // debounced "kill" from valid channel-6 pulses
  bool channel_ok;   // channel 6 had a good pulse within the link timeout
  bool arm_request;  // kill -> run observed this iteration, as described above
};
class KillSwitch {
 public:
  explicit KillSwitch(const Switch& sw = Switch()) : switch_(sw) {}
  KillSwitchOutput update(uint16_t pulse_us, bool fresh, bool channel_ok, bool link_ok);
  Switch::Position position() const { return switch_.position(); }

 private:
  Switch switch_;
  bool off_seen_with_link_ = false;
};

class Receiver {
 public:
  explicit Receiver(const Config& config = Config()) : config_(config) {}
  // New thresholds (a transmitter calibration, calibration::receiver_config()) from the next
  // update() on; the channels' state is kept.
  void configure(const Config& config) { config_ = config; }

  // snapshot: hal::pulse_capture::read(); now_ticks: hal::clock::now_ticks() (0.5 us).
  void update(const hal::pulse_capture::Snapshot& snapshot, uint32_t now_ticks);

  // The channels as the rest of the firmware should see them (us, fresh mask, newest time).
  const quad::ReceiverPulses& pulses() const { return pulses_; }
  Link link() const { return link_; }
  bool link_ok() const { return link_ == Link::kOk; }
  // bit n: channel n holds a value from a good pulse no older than hold_ms.
  uint8_t valid_mask() const { return valid_; }
  // bit n: channel n had a good pulse within link_timeout_ms (what "alive" means for the sticks,
  // applied to every channel: channel 6's own loss is detected the same way).
  uint8_t alive_mask() const { return alive_; }
  // The receiver is signalling its own failsafe through the throttle value (see above).
  bool throttle_failsafe() const { return throttle_failsafe_; }
  uint16_t rejected_pulses() const { return rejected_; }  // out-of-range pulses seen
  uint16_t link_losses() const { return link_losses_; }

 private:
  Config config_;
  quad::ReceiverPulses pulses_ = {{1000, 1500, 1500, 1500, 1000, 1000}, 0, 0};
  uint8_t last_count_[quad::kReceiverChannels] = {};
  uint32_t last_good_ticks_[quad::kReceiverChannels] = {};
  uint8_t ever_good_ = 0;
  uint8_t valid_ = 0;
  uint8_t alive_ = 0;
  uint8_t low_throttle_frames_ = 0;
  bool throttle_failsafe_ = false;
  Link link_ = Link::kNeverSeen;
  uint16_t rejected_ = 0;
  uint16_t link_losses_ = 0;
};

}  // namespace receiver
