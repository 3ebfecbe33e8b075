// SPDX-License-Identifier: BSD-3-Clause
// twi_async.h - queued register reads run by the TWI interrupt (ISR(TWI_vect) on the AVR), written
// against the same register interface as twi::Master (twi_master.h) so the host runs the same
// state machine over its emulated TWI unit.
//
// A read is START, SLA+W, register, repeated START, SLA+R, bytes (ACK all but the last). Queued
// reads are chained with repeated STARTs; the last one ends with a STOP. Every method runs with
// interrupts off (the caller's lock; on_interrupt is the ISR itself).
#pragma once

#include <stdint.h>

#include "hal/clock.h"
#include "hal/i2c.h"
#include "twi_master.h"

namespace hal {
namespace twi {

template <class Regs>
class AsyncReader {
 public:
  static constexpr uint8_t kSlots = i2c::kReadQueueSlots;
  static constexpr uint8_t kTwie = 1u << 0;

  explicit AsyncReader(Regs& regs) : r_(regs) {}

  // Appends a job; it goes on the bus at start() (or at once when the queue is running). False
  // when the queue is full; the job is then untouched.
  bool queue(i2c::ReadJob& job, uint16_t timeout_us) {
    if (count_ == kSlots) return false;
    job.timeout_us = timeout_us;
    job.state = i2c::ReadJob::kQueued;
    job.status = i2c::Status::kOk;
    if (running_) {
      job.deadline_ticks = last_deadline_ + (uint32_t)timeout_us * clock::kTicksPerUs;
      last_deadline_ = job.deadline_ticks;
    }
    jobs_[(uint8_t)((head_ + count_) % kSlots)] = &job;
    ++count_;
    return true;
  }

  // Forgets every job (the host fake's reset between tests; the jobs' owners are gone too).
  void reset() {
    head_ = count_ = index_ = 0;
    running_ = false;
    phase_ = kStarted;
  }

  bool running() const { return running_; }
  bool idle() const { return count_ == 0; }

  // Puts the first queued job on the bus, unless the bus is in use already. Deadlines count from
  // now: each job's from the one before it, so a queue gets the sum of its jobs' budgets and a
  // stuck bus costs at most that.
  void start(uint32_t now_ticks) {
    if (running_ || count_ == 0) return;
    // A STOP still going out (TWSTO reads 1 until it has): the unit ignores a START meanwhile.
    if (r_.control() & kTwsto) return;
    uint32_t t = now_ticks;
    for (uint8_t k = 0; k < count_; ++k) {
      i2c::ReadJob& j = *jobs_[(uint8_t)((head_ + k) % kSlots)];
      t += (uint32_t)j.timeout_us * clock::kTicksPerUs;
      j.deadline_ticks = t;
    }
    last_deadline_ = t;
    running_ = true;
    begin(kTwsta);
  }

  // One step of the protocol: TWINT is set. The ISR's whole body.
  void on_interrupt() {
    if (!running_ || count_ == 0) {
      r_.control(kTwen);  // a stray TWINT: leave the bus alone, interrupts off
      return;
    }
    i2c::ReadJob& j = *jobs_[head_];
    const uint8_t st = r_.status();
    switch (phase_) {
      case kStarted:
        if (st != kStart && st != kRepeatedStart) return fail(st);
        r_.data((uint8_t)(j.address << 1));
        return next(kAddressW, 0);
      case kAddressW:
        // simavr 1.6 reports 0x28/0x30 here instead of 0x18/0x20, as twi::Master knows.
        if (st == kSlaWAck || st == kDataTxAck) {
          r_.data(j.reg);
          return next(kRegister, 0);
        }
        if (st == kSlaWNack || st == kDataTxNack) return done(i2c::Status::kAddressNack);
        return fail(st);
      case kRegister:
        if (st == kDataTxAck) {
          phase_ = kRestarted;
          r_.control((uint8_t)(kTwint | kTwsta | kTwen | kTwie));
          return;
        }
        if (st == kDataTxNack) return done(i2c::Status::kDataNack);
        return fail(st);
      case kRestarted:
        if (st != kStart && st != kRepeatedStart) return fail(st);
        r_.data((uint8_t)((j.address << 1) | 1));
        return next(kAddressR, 0);
      case kAddressR:
        if (st == kSlaRAck) {
          index_ = 0;
          return next(kData, j.length > 1 ? kTwea : 0);
        }
        if (st == kSlaRNack) return done(i2c::Status::kAddressNack);
        return fail(st);
      case kData: {
        const bool last = (uint8_t)(index_ + 1) >= j.length;
        if (st != (last ? kDataRxNack : kDataRxAck)) return fail(st);
        j.data[index_++] = r_.data();
        if (last) return done(i2c::Status::kOk);
        return next(kData, (uint8_t)(index_ + 1) < j.length ? kTwea : 0);
      }
    }
  }

  // A deadline passed (the caller checked): the unit is reset, the job on the bus ends kTimeout
  // and every job behind it ends kTimeout unsent (ReadJob::kAborted).
  void abort_all() { end_all(i2c::Status::kTimeout); }

  // The job at the head of the queue (nullptr when empty).
  const i2c::ReadJob* head() const { return count_ ? jobs_[head_] : nullptr; }

 private:
  enum Phase : uint8_t { kStarted, kAddressW, kRegister, kRestarted, kAddressR, kData };

  void begin(uint8_t start_bits) {
    phase_ = kStarted;
    r_.control((uint8_t)(kTwint | start_bits | kTwen | kTwie));
  }
  void next(Phase p, uint8_t ack) {
    phase_ = p;
    r_.control((uint8_t)(kTwint | kTwen | kTwie | ack));
  }
  void pop() {
    head_ = (uint8_t)((head_ + 1) % kSlots);
    --count_;
  }

  // The job is over and we still own the bus: the next one follows with a repeated START, or a
  // STOP ends the queue (no interrupt after a STOP).
  void done(i2c::Status s) {
    i2c::ReadJob& j = *jobs_[head_];
    j.status = s;
    j.state = i2c::ReadJob::kDone;
    pop();
    if (count_) {
      begin(kTwsta);
    } else {
      running_ = false;
      r_.control((uint8_t)(kTwint | kTwsto | kTwen));
    }
  }

  // An unexpected status (bus error, lost arbitration): the unit cannot be trusted. Switching
  // TWEN off releases the lines; this job fails, the ones behind it end unsent (the caller stops
  // reading after a bus fault, as after a polled one).
  void fail(uint8_t st) { end_all(st == kArbitrationLost ? i2c::Status::kArbitrationLost : i2c::Status::kBusError); }
  void end_all(i2c::Status s) {
    r_.control(0);
    r_.control(kTwen);
    bool first = running_;  // only the job on the bus was sent
    running_ = false;
    while (count_) {
      i2c::ReadJob& j = *jobs_[head_];
      j.status = s;
      j.state = first ? i2c::ReadJob::kDone : i2c::ReadJob::kAborted;
      first = false;
      pop();
    }
  }

  Regs& r_;
  i2c::ReadJob* jobs_[kSlots] = {};
  uint32_t last_deadline_ = 0;
  uint8_t head_ = 0, count_ = 0, index_ = 0;
  Phase phase_ = kStarted;
  bool running_ = false;
};

// What both implementations' i2c::queue_read / finish / start_queued run. Port provides a scope
// guard type `Guard` (interrupts off), `uint32_t now_ticks()` for use under it, and
// `void service(AsyncReader&)`: the host steps the state machine while TWINT is set (its
// interrupt); the AVR's ISR does that by itself, so there it does nothing.
template <class Port, class Regs>
bool queue_job(AsyncReader<Regs>& reader, i2c::ReadJob& job, uint8_t address, uint8_t reg, uint8_t* data,
               uint8_t length, uint16_t timeout_us) {
  if (address > 0x7F || length == 0 || !data || job.state == i2c::ReadJob::kQueued) return false;
  job.address = address;
  job.reg = reg;
  job.data = data;
  job.length = length;
  typename Port::Guard guard;
  return reader.queue(job, timeout_us);
}

template <class Port, class Regs>
void start_jobs(AsyncReader<Regs>& reader) {
  {
    typename Port::Guard guard;
    reader.start(Port::now_ticks());
  }
  Port::service(reader);
}

// Under the guard: start the queue if it is idle, end it if the job on the bus is past its deadline.
template <class Port, class Regs>
void advance(AsyncReader<Regs>& reader) {
  const uint32_t now = Port::now_ticks();
  reader.start(now);
  const i2c::ReadJob* head = reader.head();
  if (reader.running() && head && time_reached(now, head->deadline_ticks)) reader.abort_all();
}

template <class Port, class Regs>
i2c::Status finish_job(AsyncReader<Regs>& reader, i2c::ReadJob& job, i2c::Stats& stats) {
  if (job.state == i2c::ReadJob::kIdle) return i2c::Status::kBadArgument;
  for (;;) {
    {
      typename Port::Guard guard;
      if (job.state != i2c::ReadJob::kQueued) break;
      advance<Port>(reader);
    }
    Port::service(reader);
  }
  const i2c::Status s = job.status;
  const bool sent = job.state == i2c::ReadJob::kDone;
  job.state = i2c::ReadJob::kIdle;
  if (sent) detail::count_status(stats, s);
  return s;
}

// Blocking transfers wait for the queue: its jobs finish (their owners read the outcome later).
template <class Port, class Regs>
void settle_jobs(AsyncReader<Regs>& reader) {
  for (;;) {
    {
      typename Port::Guard guard;
      if (reader.idle()) return;
      advance<Port>(reader);
    }
    Port::service(reader);
  }
}

}  // namespace twi
}  // namespace hal
