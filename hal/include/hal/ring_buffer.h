// SPDX-License-Identifier: BSD-3-Clause
// ring_buffer.h - single-producer single-consumer byte FIFO over storage its owner provides.
//
// One side is an ISR, the other the main loop. Each index is written by one side only and is
// one byte, so no lock is needed on the AVR. A full buffer drops the new byte and counts it: a
// byte already accepted is never overwritten (a half-overwritten NMEA sentence would be worse
// than a counted, missing one).
#pragma once

#include <stdint.h>

namespace hal {

class ByteRing {
 public:
  static constexpr uint8_t kMaxCapacity = 128;  // free-running 8-bit indices need size <= 128

  // capacity must be a power of two from 2 to 128; anything else yields a ring of capacity 0
  // that rejects every byte (and counts it), so a configuration slip is visible, not a crash.
  ByteRing(uint8_t* storage, uint8_t capacity)
      : data_(storage),
        mask_(valid_capacity(capacity) ? (uint8_t)(capacity - 1) : 0),
        capacity_(valid_capacity(capacity) ? capacity : 0) {}

  static constexpr bool valid_capacity(uint8_t c) { return c >= 2 && c <= kMaxCapacity && (c & (c - 1)) == 0; }

  // Producer side.
  bool push(uint8_t byte) {
    uint8_t head = head_;
    if ((uint8_t)(head - tail_) >= capacity_) {
      if (dropped_ != 0xFFFF) ++dropped_;
      return false;
    }
    data_[head & mask_] = byte;
    head_ = (uint8_t)(head + 1);  // publish after the store
    return true;
  }

  // Consumer side.
  bool pop(uint8_t& byte) {
    uint8_t tail = tail_;
    if (tail == head_) return false;
    byte = data_[tail & mask_];
    tail_ = (uint8_t)(tail + 1);
    return true;
  }
  bool peek(uint8_t& byte) const {
    if (tail_ == head_) return false;
    byte = data_[tail_ & mask_];
    return true;
  }

  uint8_t size() const { return (uint8_t)(head_ - tail_); }
  uint8_t free_space() const { return (uint8_t)(capacity_ - size()); }
  uint8_t capacity() const { return capacity_; }
  bool empty() const { return head_ == tail_; }
  bool full() const { return size() >= capacity_; }
  // Bytes refused because the ring was full (saturates at 65535).
  uint16_t dropped() const { return dropped_; }
  // Producer side: account for bytes the producer gave up on without offering them.
  void add_dropped(uint16_t n) {
    uint32_t d = (uint32_t)dropped_ + n;
    dropped_ = d > 0xFFFF ? 0xFFFF : (uint16_t)d;
  }
  // Consumer side: forget everything queued (on a re-open, say).
  void clear() { tail_ = head_; }

 private:
  uint8_t* data_;
  uint8_t mask_;
  uint8_t capacity_;
  volatile uint8_t head_ = 0;
  volatile uint8_t tail_ = 0;
  volatile uint16_t dropped_ = 0;
};

}  // namespace hal
