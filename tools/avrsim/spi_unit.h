// SPDX-License-Identifier: BSD-3-Clause
// spi_unit.h - the ATmega2560's SPI master, done by the host instead of simavr 1.6 (which takes
// 100 us per byte whatever the clock), with a slave behind it.
//
// Timing from the registers (datasheet 21.5): SCK = F_CPU / divider, divider 4, 16, 64 or 128
// from SPR1:0, halved by SPI2X; a byte is 8 SCK periods (at 16 MHz, divider 2: 16 cycles = 1 us).
// SPIF rises when the byte is in; it is cleared by entering the SPI ISR, or by reading SPSR with
// SPIF set and then touching SPDR. Writing SPDR during a transfer sets WCOL and is ignored.
// The slave's chip select is a port pin (SD card: PB0 = Arduino pin 53, active low).
#pragma once

#include <stdint.h>

struct avr_t;
struct avr_irq_t;

namespace avrsim {

// What sits on MISO/MOSI: anything of this shape (the SD card model included, see SpiSlaveRef).
class SpiSlave {
 public:
  virtual ~SpiSlave() = default;
  virtual uint8_t exchange(uint8_t mosi) = 0;   // one byte in each direction
  virtual void select(bool selected) = 0;       // chip select asserted (pin low) or released
  virtual void set_time_us(uint64_t t_us) = 0;  // simulated time, for busy periods and timeouts
};

// Adapts any object with exchange(uint8_t) -> uint8_t, select(bool) and set_time_us(uint64_t)
// (e.g. devices::SdCard) without it deriving from SpiSlave.
template <class T>
class SpiSlaveRef : public SpiSlave {
 public:
  explicit SpiSlaveRef(T& t) : t_(t) {}
  uint8_t exchange(uint8_t mosi) override { return (uint8_t)t_.exchange(mosi); }
  void select(bool selected) override { t_.select(selected); }
  void set_time_us(uint64_t t_us) override { t_.set_time_us(t_us); }

 private:
  T& t_;
};

class SpiUnit {
 public:
  // cs_port/cs_bit: the slave's chip-select pin ('B', 0 for pin 53).
  SpiUnit(avr_t* avr, char cs_port = 'B', uint8_t cs_bit = 0);
  ~SpiUnit();
  SpiUnit(const SpiUnit&) = delete;
  SpiUnit& operator=(const SpiUnit&) = delete;

  // Null: nothing on the bus (MISO floats high, 0xFF). Not owned.
  void attach(SpiSlave* slave) { slave_ = slave; }
  SpiSlave* slave() const { return slave_; }

  // Faults: the card pulled out (reads 0xFF, select ignored) or holding MISO low (busy, 0x00).
  enum class Fault : uint8_t { kNone, kPulled, kStalled };
  void set_fault(Fault f) { fault_ = f; }
  Fault fault() const { return fault_; }

  void reset();
  uint32_t byte_cycles() const;  // from SPCR/SPSR now
  bool busy() const { return busy_; }
  bool selected() const { return selected_; }

  struct Stats {
    uint64_t bytes = 0, busy_cycles = 0, collisions = 0, selects = 0;
  };
  const Stats& stats() const { return stats_; }

 private:
  static void write_spdr(avr_t* avr, uint16_t addr, uint8_t v, void* param);
  static uint8_t read_spdr(avr_t* avr, uint16_t addr, void* param);
  static void write_spsr(avr_t* avr, uint16_t addr, uint8_t v, void* param);
  static uint8_t read_spsr(avr_t* avr, uint16_t addr, void* param);
  static void write_spcr(avr_t* avr, uint16_t addr, uint8_t v, void* param);
  static uint64_t complete(avr_t* avr, uint64_t when, void* param);
  static void cs_changed(avr_irq_t* irq, uint32_t value, void* param);
  void clear_flags_if_armed();

  avr_t* avr_;
  struct Vector;
  Vector* vector_;
  avr_irq_t* cs_irq_ = nullptr;
  SpiSlave* slave_ = nullptr;
  Fault fault_ = Fault::kNone;
  bool busy_ = false;
  bool flag_read_ = false;  // SPSR was read with SPIF set: the next SPDR access clears it
  bool selected_ = false;
  uint8_t shift_out_ = 0;
  Stats stats_;
};

}  // namespace avrsim
