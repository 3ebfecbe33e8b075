// SPDX-License-Identifier: BSD-3-Clause
// streams.cpp - stream periods from the link's byte budget, and which stream goes next.
#include "hal/progmem.h"
#include "telemetry.h"

namespace telemetry {

namespace {

// Wrap-safe "a is at or after b" for millisecond clocks.
bool reached(uint32_t now_ms, uint32_t due_ms) { return (int32_t)(now_ms - due_ms) >= 0; }

uint16_t clamp_period(uint32_t ms) { return ms > 0xFFFF ? (uint16_t)0xFFFF : ms == 0 ? (uint16_t)1 : (uint16_t)ms; }

}  // namespace

constexpr uint8_t StreamScheduler::kNone;  // C++14: EXPECT_EQ binds it by reference

bool StreamScheduler::plan(uint32_t baud, const StreamSpec* specs, uint8_t count, uint32_t now_ms) {
  count_ = 0;
  specs_ = specs;
  budget_ = baud / 10 * kStreamSharePct / 100;
  if (count > kMaxStreams) return false;
  uint32_t essential = 0, rest = 0;
  for (uint8_t i = 0; i < count; ++i) {
    if (specs[i].wanted_hz == 0) return false;
    const uint32_t bytes_per_s = (uint32_t)specs[i].frame_bytes * specs[i].wanted_hz;
    if (specs[i].essential) {
      essential += bytes_per_s;
    } else {
      rest += bytes_per_s;
    }
  }
  if (essential > budget_) return false;
  const uint32_t left = budget_ - essential;
  for (uint8_t i = 0; i < count; ++i) {
    const uint32_t wanted_ms = (1000UL + specs[i].wanted_hz - 1) / specs[i].wanted_hz;
    if (specs[i].essential || rest <= left) {
      period_ms_[i] = clamp_period(wanted_ms);
    } else if (left == 0) {
      period_ms_[i] = 0xFFFF;
    } else {
      // Slowed by rest / left: period = 1000 * rest / (hz * left), rounded up so the sum fits.
      // In 32 bits: rest <= kMaxStreams * 255 * 100 bytes/s, so 1000 * rest < 2^31.
      const uint32_t num = 1000UL * rest;
      const uint32_t den = (uint32_t)specs[i].wanted_hz * left;
      period_ms_[i] = clamp_period((num + den - 1) / den);
    }
    // Staggered start, so streams of one rate do not all fall due on the same iteration.
    due_ms_[i] = now_ms + i;
  }
  count_ = count;
  deferred_ = 0;
  return true;
}

uint32_t StreamScheduler::planned_bytes_per_s() const {
  uint32_t total = 0;
  for (uint8_t i = 0; i < count_; ++i) total += (uint32_t)specs_[i].frame_bytes * 1000UL / period_ms_[i];
  return total;
}

uint8_t StreamScheduler::next(uint32_t now_ms, uint8_t tx_space) {
  uint8_t best = kNone;
  uint32_t best_late = 0;
  for (uint8_t i = 0; i < count_; ++i) {
    if (!reached(now_ms, due_ms_[i])) continue;
    const uint32_t late = now_ms - due_ms_[i];
    if (best == kNone || late > best_late) {
      best = i;
      best_late = late;
    }
  }
  if (best == kNone) return kNone;
  if (specs_[best].frame_bytes > tx_space) {
    ++deferred_;
    return kNone;
  }
  // Next due one period on; a stream that fell more than a period behind (a stalled link)
  // restarts from now instead of sending a burst to catch up.
  due_ms_[best] += period_ms_[best];
  if (reached(now_ms, due_ms_[best])) due_ms_[best] = now_ms + period_ms_[best];
  return best;
}

void TextBuilder::add(const char* s, bool in_flash) {
  for (;; ++s) {
    const char c = in_flash ? (char)pgm_read_byte(s) : *s;
    if (c == '\0' || length_ >= kStatustextChars) break;
    text_[length_++] = c;
  }
  text_[length_] = '\0';
}

void Notices::observe(uint32_t refusal_bits, uint8_t failsafe_reason) {
  if (refusal_bits != refusal_) {
    refusal_ = refusal_bits;
    refusal_pending_ = refusal_bits != 0;
  }
  if (failsafe_reason != failsafe_) {
    failsafe_ = failsafe_reason;
    failsafe_pending_ = failsafe_reason != 0;
  }
}

bool admit_frame(TxStats& stats, uint8_t frame_bytes, uint8_t tx_space) {
  if (frame_bytes > tx_space) {
    ++stats.dropped;
    return false;
  }
  ++stats.frames;
  return true;
}

}  // namespace telemetry
