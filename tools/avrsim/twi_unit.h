// SPDX-License-Identifier: BSD-3-Clause
// twi_unit.h - the ATmega2560's TWI (I2C) master, done by the host instead of simavr 1.6, so a
// transfer takes what the real bus takes (../shared/notes/simavr-1.6.md: 1.6 charges nothing for
// START and SLA+W and ~9 us per byte whatever TWBR says).
//
// Bus timing from the registers (datasheet 24.5.2): one SCL period is 16 + 2 TWBR 4^TWPS CPU
// cycles. Charged per action: START 1 period, repeated START 1.5 periods (SCL low, SDA set-up,
// hold), a byte with its acknowledge 9 periods, STOP 1 period. At 16 MHz, TWBR 12, TWPS 0
// (400 kHz) a byte is 360 cycles = 22.5 us.
//
// TWCR, TWSR, TWDR, TWBR and the TWI vector are taken over from simavr after avr_init(). The
// status codes are the datasheet's (0x18/0x20 after SLA+W, where 1.6 said 0x28/0x30); TWINT is
// cleared by writing one, TWWC is set by a TWDR write while TWINT is low, TWSTO clears itself
// when the STOP is out. Master modes only.
#pragma once

#include <stdint.h>

#include <functional>

#include "i2c_device.h"

struct avr_t;
struct avr_irq_t;

namespace avrsim {

class TwiUnit {
 public:
  // Returns the slave answering at a 7-bit address, or null (the address is NACKed).
  using Lookup = std::function<hal::fake::I2cDevice*(uint8_t address)>;

  TwiUnit(avr_t* avr, Lookup lookup);
  ~TwiUnit();
  TwiUnit(const TwiUnit&) = delete;
  TwiUnit& operator=(const TwiUnit&) = delete;

  // After the chip was reset: registers are zero again, nothing is in flight.
  void reset();

  // Durations in CPU cycles from the current TWBR/TWPS.
  uint32_t scl_period_cycles() const;
  uint32_t start_cycles() const { return scl_period_cycles(); }
  uint32_t repeated_start_cycles() const { return scl_period_cycles() * 3 / 2; }
  uint32_t byte_cycles() const { return scl_period_cycles() * 9; }
  uint32_t stop_cycles() const { return scl_period_cycles(); }

  struct Stats {
    uint64_t starts = 0, repeated_starts = 0, stops = 0, bytes = 0;
    uint64_t busy_cycles = 0;  // sum of the durations charged
  };
  const Stats& stats() const { return stats_; }
  bool busy() const { return action_ != Action::kNone; }
  // Raised with TWSR (prescaler masked) after every action that completes, e.g. for a VCD trace.
  void set_trace_irq(avr_irq_t* irq) { trace_irq_ = irq; }

 private:
  enum class Action : uint8_t { kNone, kStart, kRepeatedStart, kAddress, kWrite, kRead, kStop };
  static void write_twcr(avr_t* avr, uint16_t addr, uint8_t v, void* param);
  static void write_twdr(avr_t* avr, uint16_t addr, uint8_t v, void* param);
  static void write_twsr(avr_t* avr, uint16_t addr, uint8_t v, void* param);
  static void write_plain(avr_t* avr, uint16_t addr, uint8_t v, void* param);
  static uint64_t complete(avr_t* avr, uint64_t when, void* param);
  void on_twcr(uint8_t v);
  void begin(Action a, uint32_t cycles);
  void finish();
  void set_status(uint8_t s);
  void raise_twint();

  avr_t* avr_;
  Lookup lookup_;
  struct Vector;
  Vector* vector_;  // the TWI interrupt vector (simavr's avr_int_vector_t)
  Action action_ = Action::kNone;
  bool owner_ = false;  // we sent a START and no STOP yet
  bool reading_ = false;
  bool stop_then_start_ = false;
  hal::fake::I2cDevice* slave_ = nullptr;
  avr_irq_t* trace_irq_ = nullptr;
  Stats stats_;
};

}  // namespace avrsim
