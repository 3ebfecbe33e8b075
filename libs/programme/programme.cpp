// SPDX-License-Identifier: BSD-3-Clause
#include "programme.h"

namespace programme {

Decision Programme::update(Edge edge, bool allowed, bool item_active) {
  if (running_ && !item_active) {  // ran to its end (or never got going): done
    running_ = false;
    ++completed_;
    next_ = (uint8_t)((next_ + 1) % count_);
  }
  if (!allowed || edge == Edge::kOff) {
    // Stop whatever runs, even an item that is done but still flying (a mission holding at its
    // last waypoint). One still running is aborted, and the list moves on all the same.
    const uint8_t stopped = next_;
    if (running_) next_ = (uint8_t)((next_ + 1) % count_);
    running_ = false;
    return {Action::kStop, stopped};
  }
  if (!running_ && edge == Edge::kOn) {
    running_ = true;
    return {Action::kStart, next_};
  }
  return {Action::kNone, next_};
}

}  // namespace programme
