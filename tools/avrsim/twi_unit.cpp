// SPDX-License-Identifier: BSD-3-Clause
#include "twi_unit.h"

#include <sim_avr.h>
#include <sim_cycle_timers.h>
#include <sim_interrupts.h>
#include <sim_irq.h>
#include <sim_regbit.h>

#include "regbit.h"

#include <cstring>

namespace avrsim {
namespace {
// Data-space addresses (ATmega2560 datasheet, register summary).
constexpr uint16_t kTwbr = 0xB8, kTwsr = 0xB9, kTwar = 0xBA, kTwdr = 0xBB, kTwcr = 0xBC, kTwamr = 0xBD;
constexpr uint8_t kTwint = 0x80, kTwea = 0x40, kTwsta = 0x20, kTwsto = 0x10, kTwwc = 0x08, kTwen = 0x04, kTwie = 0x01;
constexpr uint8_t kTwiVector = 39;  // TWI_vect

// simavr's handlers for these registers are replaced, not chained: its TWI state machine must
// not run next to this one.
void take_over(avr_t* avr, uint16_t addr, avr_io_write_t w, void* param) {
  auto& io = avr->io[AVR_DATA_TO_IO(addr)];
  io.w.c = w;
  io.w.param = param;
  io.r.c = nullptr;
  io.r.param = nullptr;
}
}  // namespace

struct TwiUnit::Vector {
  avr_int_vector_t v;
};

TwiUnit::TwiUnit(avr_t* avr, Lookup lookup) : avr_(avr), lookup_(std::move(lookup)), vector_(new Vector) {
  std::memset(&vector_->v, 0, sizeof vector_->v);
  vector_->v.vector = kTwiVector;
  vector_->v.enable = regbit(kTwcr, 0);
  vector_->v.raised = regbit(kTwcr, 7);
  vector_->v.raise_sticky = 1;  // TWINT stays set in the ISR until software writes one to it
  avr_register_vector(avr_, &vector_->v);
  take_over(avr_, kTwcr, &TwiUnit::write_twcr, this);
  take_over(avr_, kTwdr, &TwiUnit::write_twdr, this);
  take_over(avr_, kTwsr, &TwiUnit::write_twsr, this);
  take_over(avr_, kTwbr, &TwiUnit::write_plain, this);
  take_over(avr_, kTwar, &TwiUnit::write_plain, this);
  take_over(avr_, kTwamr, &TwiUnit::write_plain, this);
  reset();
}

TwiUnit::~TwiUnit() {
  avr_cycle_timer_cancel(avr_, &TwiUnit::complete, this);
  // simavr's vector table still points here: the unit must not die before the chip stops running.
  delete vector_;
}

void TwiUnit::reset() {
  avr_cycle_timer_cancel(avr_, &TwiUnit::complete, this);
  action_ = Action::kNone;
  owner_ = false;
  reading_ = false;
  stop_then_start_ = false;
  slave_ = nullptr;
  avr_->data[kTwsr] = 0xF8;  // "no relevant state information"
  avr_->data[kTwdr] = 0xFF;
  avr_->data[kTwar] = 0xFE;
}

uint32_t TwiUnit::scl_period_cycles() const {
  uint32_t prescale = 1u << (2 * (avr_->data[kTwsr] & 3));
  return 16u + 2u * avr_->data[kTwbr] * prescale;
}

void TwiUnit::write_plain(avr_t* avr, uint16_t addr, uint8_t v, void*) { avr->data[addr] = v; }

void TwiUnit::write_twsr(avr_t* avr, uint16_t addr, uint8_t v, void*) {
  avr->data[addr] = (uint8_t)((avr->data[addr] & 0xF8) | (v & 0x03));  // only TWPS is writable
}

void TwiUnit::write_twdr(avr_t* avr, uint16_t addr, uint8_t v, void* param) {
  TwiUnit* t = static_cast<TwiUnit*>(param);
  if (!(avr->data[kTwcr] & kTwint) || t->busy()) {
    avr->data[kTwcr] |= kTwwc;  // write collision: the byte is not taken
    return;
  }
  avr->data[kTwcr] &= (uint8_t)~kTwwc;
  avr->data[addr] = v;
}

void TwiUnit::write_twcr(avr_t*, uint16_t, uint8_t v, void* param) { static_cast<TwiUnit*>(param)->on_twcr(v); }

void TwiUnit::set_status(uint8_t s) {
  avr_->data[kTwsr] = (uint8_t)((s & 0xF8) | (avr_->data[kTwsr] & 3));
  if (trace_irq_) avr_raise_irq(trace_irq_, s & 0xF8);
}

void TwiUnit::raise_twint() {
  avr_->data[kTwcr] |= kTwint;
  if (avr_->data[kTwcr] & kTwie) avr_raise_interrupt(avr_, &vector_->v);
}

void TwiUnit::on_twcr(uint8_t v) {
  uint8_t& twcr = avr_->data[kTwcr];
  const bool flag_was_set = (twcr & kTwint) != 0;
  const bool clear_flag = (v & kTwint) != 0;
  // Writable: TWEA TWSTA TWSTO TWEN TWIE; TWWC is read-only; TWINT is cleared by writing one.
  twcr = (uint8_t)((v & (kTwea | kTwsta | kTwsto | kTwen | kTwie)) | (twcr & kTwwc) |
                   ((flag_was_set && !clear_flag) ? kTwint : 0));
  if (!(v & kTwen)) {
    // Unit off: SDA and SCL are released at once, whatever was going on.
    avr_cycle_timer_cancel(avr_, &TwiUnit::complete, this);
    action_ = Action::kNone;
    owner_ = false;
    slave_ = nullptr;
    set_status(0xF8);
    twcr &= (uint8_t)~kTwsto;
    return;
  }
  if (busy()) return;  // the hardware ignores new commands while it shifts
  if (!clear_flag) {
    if ((twcr & kTwint) && (twcr & kTwie)) avr_raise_interrupt(avr_, &vector_->v);
    return;
  }
  twcr &= (uint8_t)~kTwwc;
  const uint8_t status = avr_->data[kTwsr] & 0xF8;
  if (v & kTwsta) {
    if (owner_ && (v & kTwsto)) {
      stop_then_start_ = true;
      begin(Action::kStop, stop_cycles());
    } else if (owner_) {
      begin(Action::kRepeatedStart, repeated_start_cycles());
    } else {
      begin(Action::kStart, start_cycles());
    }
    return;
  }
  if (v & kTwsto) {
    if (owner_) {
      begin(Action::kStop, stop_cycles());
    } else {
      twcr &= (uint8_t)~kTwsto;  // no bus to release: TWSTO just recovers from an error state
    }
    return;
  }
  switch (status) {
    case 0x08:
    case 0x10: begin(Action::kAddress, byte_cycles()); break;
    case 0x18:
    case 0x20:
    case 0x28:
    case 0x30: begin(Action::kWrite, byte_cycles()); break;
    case 0x40:
    case 0x50: begin(Action::kRead, byte_cycles()); break;
    default: break;  // 0x48/0x58 want a STOP or START; anything else: nothing happens on the bus
  }
}

void TwiUnit::begin(Action a, uint32_t cycles) {
  action_ = a;
  stats_.busy_cycles += cycles;
  avr_cycle_timer_register(avr_, cycles, &TwiUnit::complete, this);
}

uint64_t TwiUnit::complete(avr_t*, uint64_t, void* param) {
  static_cast<TwiUnit*>(param)->finish();
  return 0;
}

void TwiUnit::finish() {
  const Action a = action_;
  action_ = Action::kNone;
  uint8_t& twcr = avr_->data[kTwcr];
  switch (a) {
    case Action::kNone: return;
    case Action::kStart:
      ++stats_.starts;
      owner_ = true;
      slave_ = nullptr;
      set_status(0x08);
      raise_twint();
      return;
    case Action::kRepeatedStart:
      ++stats_.repeated_starts;
      slave_ = nullptr;
      set_status(0x10);
      raise_twint();
      return;
    case Action::kAddress: {
      ++stats_.bytes;
      const uint8_t sla = avr_->data[kTwdr];
      reading_ = (sla & 1) != 0;
      hal::fake::I2cDevice* dev = lookup_ ? lookup_((uint8_t)(sla >> 1)) : nullptr;
      const bool ack = dev && dev->on_start(reading_);
      slave_ = ack ? dev : nullptr;
      set_status(reading_ ? (ack ? 0x40 : 0x48) : (ack ? 0x18 : 0x20));
      raise_twint();
      return;
    }
    case Action::kWrite: {
      ++stats_.bytes;
      const bool ack = slave_ && slave_->on_write(avr_->data[kTwdr]);
      set_status(ack ? 0x28 : 0x30);
      raise_twint();
      return;
    }
    case Action::kRead: {
      ++stats_.bytes;
      const bool master_acks = (twcr & kTwea) != 0;
      avr_->data[kTwdr] = slave_ ? slave_->on_read(master_acks) : 0xFF;  // nobody drives SDA: 1s
      set_status(master_acks ? 0x50 : 0x58);
      raise_twint();
      return;
    }
    case Action::kStop:
      ++stats_.stops;
      if (slave_) slave_->on_stop();
      slave_ = nullptr;
      owner_ = false;
      twcr &= (uint8_t)~kTwsto;
      set_status(0xF8);
      if (stop_then_start_) {
        stop_then_start_ = false;
        begin(Action::kStart, start_cycles());
      }
      return;  // no TWINT after a STOP
  }
}

}  // namespace avrsim
