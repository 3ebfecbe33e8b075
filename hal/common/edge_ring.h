// SPDX-License-Identifier: BSD-3-Clause
// edge_ring.h - the receiver's pin-change edges as ISR(PCINT2_vect) stores them (Timer5 count,
// overflow count, pin levels: no arithmetic, no judgement), and their decoding outside the ISR.
//
// The ISR used to decode each edge itself (32-bit time composition, a loop over the channels):
// 357 cycles worst case. Storing five bytes keeps it near 100, and the decoder runs at the loop
// rate in pulse_capture::read(), which drains the ring.
#pragma once

#include <stdint.h>

#include "clock_compose.h"
#include "pulse_decoder.h"

namespace hal {
namespace detail {

struct Edge {
  uint16_t tcnt;       // TCNT5, read first
  uint16_t overflows;  // low half of the Timer5 overflow count: edges stay decodable for 35 min
  uint8_t levels;      // PINK & pulse_capture::kChannelMask, bit 7: TOV5 was pending (read after TCNT5)
};

class EdgeRing {
 public:
  // 15 edges: a whole 22 ms frame of a sequential receiver (8 interrupts when one channel's fall
  // is the next one's rise, 14 otherwise, for 7 channels), where the loop reads every 10 ms or
  // faster.
  static constexpr uint8_t kSlots = 16;
  static constexpr uint8_t kTovPending = 0x80;
  static_assert((pulse_capture::kChannelMask & kTovPending) == 0, "the TOV5 mark needs a bit no channel uses");

  // In the ISR. A full ring drops the edge and every later one until the reader has emptied it,
  // so what it holds is an unbroken run of edges and the loss sits after the last of them.
  void push(uint16_t tcnt, uint16_t overflows, uint8_t levels) {
    const uint8_t h = head_;
    const uint8_t next = (uint8_t)((h + 1) & (kSlots - 1));
    if (next == tail_ || lost_) {
      lost_ = 1;
      return;
    }
    Edge& e = edges_[h];
    e.tcnt = tcnt;
    e.overflows = overflows;
    e.levels = levels;
    head_ = next;
  }

  // Interrupts off: the oldest edge, or false when the ring is empty. `lost` reports (and
  // clears, so the ISR stores again from now on) a drop after the last edge the ring held.
  bool pop(Edge& out, bool& lost) {
    lost = false;
    if (tail_ == head_) {
      lost = lost_ != 0;
      lost_ = 0;
      return false;
    }
    out = edges_[tail_];
    tail_ = (uint8_t)((tail_ + 1) & (kSlots - 1));
    return true;
  }

  void reset() { head_ = tail_ = lost_ = 0; }

 private:
  Edge edges_[kSlots] = {};
  uint8_t head_ = 0, tail_ = 0, lost_ = 0;
};

// The edge's 32-bit time (0.5 us ticks, compose_ticks), given the overflow count now (read with
// interrupts off after the edge was stored: never behind the edge's own count).
inline uint32_t edge_ticks(const Edge& e, uint32_t overflows_now) {
  const uint32_t overflows = overflows_now - (uint16_t)((uint16_t)overflows_now - e.overflows);
  return compose_ticks(overflows, e.tcnt, (e.levels & EdgeRing::kTovPending) != 0);
}

// What both implementations' pulse_capture::read() run: pop under their lock, decode outside it.
// Lock must provide a scope guard type `Guard` (interrupts off), and, read under it,
// `uint32_t overflows()` (the Timer5 overflow count) and `uint8_t levels()` (PINK & kChannelMask).
template <class Lock>
void drain(EdgeRing& ring, PulseDecoder& decoder) {
  for (;;) {
    Edge e;
    bool lost, got;
    uint32_t overflows;
    uint8_t levels_now = 0;
    {
      typename Lock::Guard guard;
      got = ring.pop(e, lost);
      overflows = Lock::overflows();
      // The ISR stores again from here on: the pins now are where its next edge starts from.
      if (lost) levels_now = Lock::levels();
    }
    if (!got) {
      if (lost) decoder.resync(levels_now);
      return;
    }
    decoder.on_edge((uint8_t)(e.levels & pulse_capture::kChannelMask), edge_ticks(e, overflows));
  }
}

}  // namespace detail
}  // namespace hal
