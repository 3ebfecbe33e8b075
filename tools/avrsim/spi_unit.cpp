// SPDX-License-Identifier: BSD-3-Clause
#include "spi_unit.h"

#include <avr_ioport.h>
#include <sim_avr.h>
#include <sim_cycle_timers.h>
#include <sim_interrupts.h>
#include <sim_io.h>
#include <sim_irq.h>
#include <sim_regbit.h>

#include "regbit.h"

#include <cstring>

namespace avrsim {
namespace {
constexpr uint16_t kSpcr = 0x4C, kSpsr = 0x4D, kSpdr = 0x4E;
constexpr uint8_t kSpie = 0x80, kSpe = 0x40, kMstr = 0x10;
constexpr uint8_t kSpif = 0x80, kWcol = 0x40, kSpi2x = 0x01;
constexpr uint8_t kSpiVector = 24;  // SPI_STC_vect

}  // namespace

struct SpiUnit::Vector {
  avr_int_vector_t v;
};

SpiUnit::SpiUnit(avr_t* avr, char cs_port, uint8_t cs_bit) : avr_(avr), vector_(new Vector) {
  std::memset(&vector_->v, 0, sizeof vector_->v);
  vector_->v.vector = kSpiVector;
  vector_->v.enable = regbit(kSpcr, 7);
  vector_->v.raised = regbit(kSpsr, 7);  // cleared by hardware when the ISR is entered
  avr_register_vector(avr_, &vector_->v);
  auto own = [&](uint16_t addr, avr_io_write_t w, avr_io_read_t r) {
    auto& io = avr_->io[AVR_DATA_TO_IO(addr)];
    io.w.c = w;
    io.w.param = this;
    io.r.c = r;
    io.r.param = r ? this : nullptr;
  };
  own(kSpcr, &SpiUnit::write_spcr, nullptr);
  own(kSpsr, &SpiUnit::write_spsr, &SpiUnit::read_spsr);
  own(kSpdr, &SpiUnit::write_spdr, &SpiUnit::read_spdr);
  cs_irq_ = avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ(cs_port), cs_bit);
  if (cs_irq_) avr_irq_register_notify(cs_irq_, &SpiUnit::cs_changed, this);
  reset();
}

SpiUnit::~SpiUnit() {
  avr_cycle_timer_cancel(avr_, &SpiUnit::complete, this);
  if (cs_irq_) avr_irq_unregister_notify(cs_irq_, &SpiUnit::cs_changed, this);
  delete vector_;  // simavr's table still points here: the chip must not run after this
}

void SpiUnit::reset() {
  avr_cycle_timer_cancel(avr_, &SpiUnit::complete, this);
  busy_ = false;
  flag_read_ = false;
  if (selected_ && slave_ && fault_ != Fault::kPulled) slave_->select(false);
  selected_ = false;
}

uint32_t SpiUnit::byte_cycles() const {
  static const uint32_t kDivider[4] = {4, 16, 64, 128};
  uint32_t d = kDivider[avr_->data[kSpcr] & 3];
  if (avr_->data[kSpsr] & kSpi2x) d /= 2;
  return 8 * d;
}

void SpiUnit::clear_flags_if_armed() {
  if (flag_read_) {
    avr_->data[kSpsr] &= (uint8_t) ~(kSpif | kWcol);
    flag_read_ = false;
  }
}

void SpiUnit::write_spcr(avr_t* avr, uint16_t addr, uint8_t v, void* param) {
  SpiUnit* s = static_cast<SpiUnit*>(param);
  avr->data[addr] = v;
  if (!(v & kSpe) && s->busy_) {  // disabling the unit aborts the byte
    avr_cycle_timer_cancel(avr, &SpiUnit::complete, s);
    s->busy_ = false;
  }
}

void SpiUnit::write_spsr(avr_t* avr, uint16_t addr, uint8_t v, void*) {
  avr->data[addr] = (uint8_t)((avr->data[addr] & ~kSpi2x) | (v & kSpi2x));  // only SPI2X is writable
}

uint8_t SpiUnit::read_spsr(avr_t* avr, uint16_t addr, void* param) {
  SpiUnit* s = static_cast<SpiUnit*>(param);
  if (avr->data[addr] & (kSpif | kWcol)) s->flag_read_ = true;
  return avr->data[addr];
}

uint8_t SpiUnit::read_spdr(avr_t* avr, uint16_t addr, void* param) {
  static_cast<SpiUnit*>(param)->clear_flags_if_armed();
  return avr->data[addr];
}

void SpiUnit::write_spdr(avr_t* avr, uint16_t, uint8_t v, void* param) {
  SpiUnit* s = static_cast<SpiUnit*>(param);
  s->clear_flags_if_armed();
  const uint8_t spcr = avr->data[kSpcr];
  if (!(spcr & kSpe) || !(spcr & kMstr)) return;  // slave mode is not modelled
  if (s->busy_) {
    avr->data[kSpsr] |= kWcol;
    ++s->stats_.collisions;
    return;
  }
  s->busy_ = true;
  s->shift_out_ = v;
  const uint32_t c = s->byte_cycles();
  s->stats_.busy_cycles += c;
  avr_cycle_timer_register(avr, c, &SpiUnit::complete, s);
}

uint64_t SpiUnit::complete(avr_t* avr, uint64_t, void* param) {
  SpiUnit* s = static_cast<SpiUnit*>(param);
  s->busy_ = false;
  ++s->stats_.bytes;
  uint8_t in = 0xFF;  // MISO pulled up with nobody driving it
  if (s->fault_ == Fault::kStalled) {
    in = 0x00;
  } else if (s->fault_ == Fault::kNone && s->slave_) {
    in = s->slave_->exchange(s->shift_out_);
  }
  avr->data[kSpdr] = in;
  avr_raise_interrupt(avr, &s->vector_->v);  // sets SPIF; runs the ISR only if SPIE
  return 0;
}

void SpiUnit::cs_changed(avr_irq_t*, uint32_t value, void* param) {
  SpiUnit* s = static_cast<SpiUnit*>(param);
  const bool sel = (value & 1) == 0;
  if (sel == s->selected_) return;
  s->selected_ = sel;
  if (sel) ++s->stats_.selects;
  if (s->slave_ && s->fault_ != Fault::kPulled) s->slave_->select(sel);
}

}  // namespace avrsim
