// SPDX-License-Identifier: BSD-3-Clause
// programme.h - the flight-test programme on channel 5: a configured list of manoeuvres (chirp,
// doublet or mission, each on an axis), one run per off-to-on flip of the switch, as the paper
// flew its sweeps one axis at a time.
//
// The rules, so a pilot can predict the next flip:
//   - an off-to-on flip starts the next item of the list (the first after power-up);
//   - an item that runs to its end (or cannot start, e.g. a mission without a fix) is done: the
//     next flip starts the item after it (a done mission holds its last waypoint until the flip
//     off stops it);
//   - flipping off while an item runs aborts it, and so does leaving normal armed flight (a
//     failsafe, a disarm); the next flip runs the item after it all the same, so a quick
//     on-off flick skips an item (its first trim hold has no excitation), and an aborted one is
//     flown again by going once round the list;
//   - after the last item the list starts over.
//
// Pure: the caller says what the switch did and whether an item is still running.
#pragma once

#include <stdint.h>

#include "chirp.h"

namespace programme {

// The values stored in the log's script_kind column (docs/logging.md).
enum class Kind : uint8_t { kNone = 0, kChirp = 1, kDoublet = 2, kMission = 3 };

struct Item {
  Kind kind;
  chirp::Axis axis;  // for chirps and doublets
};

enum class Edge : uint8_t { kNone, kOn, kOff };  // what channel 5 did this iteration
// kStop: make sure nothing runs (given on every flip off and every iteration the script is not
// allowed, whether or not an item was running: stopping nothing is harmless).
enum class Action : uint8_t { kNone, kStart, kStop };

struct Decision {
  Action action;
  uint8_t item;  // index of the item to start (kStart) or being stopped (kStop)
};

class Programme {
 public:
  // count: items in the list (at least 1).
  explicit Programme(uint8_t count) : count_(count ? count : 1) {}

  // One iteration. allowed: the script may run (safety::script_allowed for the item next() or
  // current()); item_active: the item started earlier is still running (its own state).
  Decision update(Edge edge, bool allowed, bool item_active);

  bool running() const { return running_; }
  // The running item, or the one the next flip starts.
  uint8_t current() const { return next_; }
  uint8_t count() const { return count_; }
  uint16_t completed() const { return completed_; }  // items run to their end (not aborted)

 private:
  uint8_t count_;
  uint8_t next_ = 0;
  bool running_ = false;
  uint16_t completed_ = 0;
};

}  // namespace programme
