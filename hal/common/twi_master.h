// SPDX-License-Identifier: BSD-3-Clause
// twi_master.h - the ATmega TWI master protocol, written against a register interface so the
// same state machine runs on the AVR (real TWCR/TWSR/TWDR) and on the host (an emulated TWI unit
// with device models behind it).
//
// Regs must provide: uint8_t control(); void control(uint8_t); uint8_t status() (prescaler bits
// masked); uint8_t data(); void data(uint8_t); uint32_t now_ticks() (0.5 us).
#pragma once

#include <stdint.h>

#include "hal/clock.h"
#include "hal/i2c.h"

namespace hal {
namespace twi {

// TWCR bits (ATmega2560 datasheet, 24.9.2).
constexpr uint8_t kTwint = 1u << 7;
constexpr uint8_t kTwea = 1u << 6;
constexpr uint8_t kTwsta = 1u << 5;
constexpr uint8_t kTwsto = 1u << 4;
constexpr uint8_t kTwen = 1u << 2;

// TWSR status codes, master modes (datasheet tables 24-3 and 24-4).
constexpr uint8_t kBusErrorStatus = 0x00;
constexpr uint8_t kStart = 0x08;
constexpr uint8_t kRepeatedStart = 0x10;
constexpr uint8_t kSlaWAck = 0x18;
constexpr uint8_t kSlaWNack = 0x20;
constexpr uint8_t kDataTxAck = 0x28;
constexpr uint8_t kDataTxNack = 0x30;
constexpr uint8_t kArbitrationLost = 0x38;
constexpr uint8_t kSlaRAck = 0x40;
constexpr uint8_t kSlaRNack = 0x48;
constexpr uint8_t kDataRxAck = 0x50;
constexpr uint8_t kDataRxNack = 0x58;

// TWBR for an SCL frequency with prescaler 1: f_scl = F_CPU / (16 + 2 TWBR).
constexpr uint8_t bit_rate_register(uint32_t f_cpu, uint32_t f_scl) {
  return (f_scl == 0 || f_cpu / f_scl <= 16) ? 0
         : ((f_cpu / f_scl - 16) / 2 > 255)  ? 255
                                             : (uint8_t)((f_cpu / f_scl - 16) / 2);
}

template <class Regs>
class Master {
 public:
  explicit Master(Regs& regs) : r_(regs) {}

  // One complete transaction: an optional write phase, an optional read phase after a repeated
  // START, then STOP. At least one phase must be non-empty.
  i2c::Status transfer(uint8_t address, const uint8_t* wdata, uint8_t wlen, uint8_t* rdata, uint8_t rlen,
                       uint16_t timeout_us) {
    if (address > 0x7F || (wlen == 0 && rlen == 0) || (wlen && !wdata) || (rlen && !rdata)) {
      return i2c::Status::kBadArgument;
    }
    deadline_ = r_.now_ticks() + (uint32_t)timeout_us * clock::kTicksPerUs;
    i2c::Status s = run(address, wdata, wlen, rdata, rlen);
    finish(s);
    return s;
  }

 private:
  i2c::Status run(uint8_t address, const uint8_t* wdata, uint8_t wlen, uint8_t* rdata, uint8_t rlen) {
    i2c::Status s;
    if (wlen) {
      if ((s = start()) != i2c::Status::kOk) return s;
      if ((s = address_phase(address, false)) != i2c::Status::kOk) return s;
      for (uint8_t i = 0; i < wlen; ++i) {
        if ((s = send(wdata[i])) != i2c::Status::kOk) return s;
      }
    }
    if (rlen) {
      if ((s = start()) != i2c::Status::kOk) return s;
      if ((s = address_phase(address, true)) != i2c::Status::kOk) return s;
      for (uint8_t i = 0; i < rlen; ++i) {
        if ((s = receive(rdata[i], i + 1 < rlen)) != i2c::Status::kOk) return s;
      }
    }
    return i2c::Status::kOk;
  }

  bool wait() {
    while (!(r_.control() & kTwint)) {
      if (time_reached(r_.now_ticks(), deadline_)) return false;
    }
    return true;
  }

  static i2c::Status classify_unexpected(uint8_t status) {
    return status == kArbitrationLost ? i2c::Status::kArbitrationLost : i2c::Status::kBusError;
  }

  i2c::Status start() {
    r_.control(kTwint | kTwsta | kTwen);
    if (!wait()) return i2c::Status::kTimeout;
    uint8_t st = r_.status();
    return (st == kStart || st == kRepeatedStart) ? i2c::Status::kOk : classify_unexpected(st);
  }

  i2c::Status address_phase(uint8_t address, bool read) {
    r_.data((uint8_t)((address << 1) | (read ? 1 : 0)));
    r_.control(kTwint | kTwen);
    if (!wait()) return i2c::Status::kTimeout;
    uint8_t st = r_.status();
    if (read) {
      if (st == kSlaRAck) return i2c::Status::kOk;
      if (st == kSlaRNack) return i2c::Status::kAddressNack;
    } else {
      // simavr 1.6 reports 0x28/0x30 here instead of 0x18/0x20; accept both.
      if (st == kSlaWAck || st == kDataTxAck) return i2c::Status::kOk;
      if (st == kSlaWNack || st == kDataTxNack) return i2c::Status::kAddressNack;
    }
    return classify_unexpected(st);
  }

  i2c::Status send(uint8_t byte) {
    r_.data(byte);
    r_.control(kTwint | kTwen);
    if (!wait()) return i2c::Status::kTimeout;
    uint8_t st = r_.status();
    if (st == kDataTxAck) return i2c::Status::kOk;
    if (st == kDataTxNack) return i2c::Status::kDataNack;
    return classify_unexpected(st);
  }

  i2c::Status receive(uint8_t& byte, bool ack) {
    r_.control((uint8_t)(kTwint | kTwen | (ack ? kTwea : 0)));
    if (!wait()) return i2c::Status::kTimeout;
    uint8_t st = r_.status();
    if (st == (ack ? kDataRxAck : kDataRxNack)) {
      byte = r_.data();
      return i2c::Status::kOk;
    }
    return classify_unexpected(st);
  }

  void finish(i2c::Status s) {
    if (s == i2c::Status::kOk || s == i2c::Status::kAddressNack || s == i2c::Status::kDataNack) {
      // We still own the bus: release it with a STOP. TWSTO clears itself once sent; the wait
      // is bounded by the transfer's deadline (extended a little so a STOP after a late NACK
      // still goes out).
      r_.control(kTwint | kTwen | kTwsto);
      deadline_ += 200u * clock::kTicksPerUs;
      while ((r_.control() & kTwsto) && !time_reached(r_.now_ticks(), deadline_)) {
      }
    }
    if (s == i2c::Status::kTimeout || s == i2c::Status::kBusError || s == i2c::Status::kArbitrationLost ||
        (r_.control() & kTwsto)) {
      // The unit's state cannot be trusted: switching TWEN off releases SDA and SCL at once.
      r_.control(0);
      r_.control(kTwen);
    }
  }

  Regs& r_;
  uint32_t deadline_ = 0;
};

// Bus recovery (NXP UM10204 3.1.16): a slave interrupted mid-byte may hold SDA low forever.
// Nine SCL pulses let it finish the byte and see a NACK; a STOP then resets every slave.
// Lines must provide: scl_low(), scl_release(), sda_low(), sda_release(), half_period_delay().
template <class Lines>
void recover_bus(Lines& lines) {
  lines.sda_release();
  lines.scl_release();
  lines.half_period_delay();
  for (uint8_t i = 0; i < 9; ++i) {
    lines.scl_low();
    lines.half_period_delay();
    lines.scl_release();
    lines.half_period_delay();
  }
  // STOP: SDA rises while SCL is high.
  lines.scl_low();
  lines.half_period_delay();
  lines.sda_low();
  lines.half_period_delay();
  lines.scl_release();
  lines.half_period_delay();
  lines.sda_release();
  lines.half_period_delay();
}

}  // namespace twi
}  // namespace hal

namespace hal {
namespace detail {
// Bookkeeping shared by both implementations' i2c::Stats.
inline i2c::Status count_status(i2c::Stats& st, i2c::Status s) {
  ++st.transfers;
  switch (s) {
    case i2c::Status::kAddressNack: ++st.address_nacks; break;
    case i2c::Status::kDataNack: ++st.data_nacks; break;
    case i2c::Status::kTimeout: ++st.timeouts; break;
    case i2c::Status::kBusError:
    case i2c::Status::kArbitrationLost: ++st.bus_errors; break;
    default: break;
  }
  return s;
}
}  // namespace detail
}  // namespace hal
