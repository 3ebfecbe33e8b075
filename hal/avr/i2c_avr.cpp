// SPDX-License-Identifier: BSD-3-Clause
#include <avr/interrupt.h>
#include <avr/io.h>

#include "hal/clock.h"
#include "hal/i2c.h"
#include "hal_avr_internal.h"
#include "i2c_backend.h"
#include "twi_async.h"
#include "twi_master.h"

namespace hal {
namespace {

struct AvrTwiRegs {
  uint8_t control() { return TWCR; }
  void control(uint8_t v) { TWCR = v; }
  uint8_t status() { return (uint8_t)(TWSR & 0xF8); }
  uint8_t data() { return TWDR; }
  void data(uint8_t v) { TWDR = v; }
  uint32_t now_ticks() { return clock::now_ticks(); }
};

// SCL = PD0, SDA = PD1. Open drain by hand: "release" is input with pull-up, "low" is output 0.
struct AvrBusLines {
  void scl_low() {
    PORTD &= (uint8_t) ~(1 << PD0);
    DDRD |= (1 << PD0);
  }
  void scl_release() {
    DDRD &= (uint8_t) ~(1 << PD0);
    PORTD |= (1 << PD0);
  }
  void sda_low() {
    PORTD &= (uint8_t) ~(1 << PD1);
    DDRD |= (1 << PD1);
  }
  void sda_release() {
    DDRD &= (uint8_t) ~(1 << PD1);
    PORTD |= (1 << PD1);
  }
  void half_period_delay() { clock::delay_us(5); }  // ~100 kHz: slow enough for any slave
};

AvrTwiRegs g_regs;
i2c::Stats g_stats;
uint8_t g_twbr = 12;
twi::AsyncReader<AvrTwiRegs> g_reader(g_regs);
// A polled transfer or a recovery owns the unit: the pre-tick compare must not start the queue
// under it (it waits for the queue first, so only jobs queued later could be pending).
volatile bool g_polling = false;

struct AvrPort {
  using Guard = hal::detail::IrqGuard;
  static uint32_t now_ticks() { return detail::now_ticks_irqs_off(); }
  static void service(twi::AsyncReader<AvrTwiRegs>&) {}  // ISR(TWI_vect) steps it
};

}  // namespace

namespace detail {
void i2c_start_queued_irqs_off() {
  if (!g_polling) g_reader.start(now_ticks_irqs_off());
}

i2c::Status i2c_transfer(uint8_t address, const uint8_t* w, uint8_t wl, uint8_t* rd, uint8_t rl, uint16_t timeout_us) {
  twi::settle_jobs<AvrPort>(g_reader);
  g_polling = true;
  twi::Master<AvrTwiRegs> m(g_regs);
  const i2c::Status s = m.transfer(address, w, wl, rd, rl, timeout_us);
  g_polling = false;
  return count_status(g_stats, s);
}
i2c::Stats& i2c_stats() { return g_stats; }
}  // namespace detail

namespace i2c {

bool queue_read(ReadJob& job, uint8_t address, uint8_t reg, uint8_t* data, uint8_t length, uint16_t timeout_us) {
  return twi::queue_job<AvrPort>(g_reader, job, address, reg, data, length, timeout_us);
}
void start_queued() { twi::start_jobs<AvrPort>(g_reader); }
Status finish(ReadJob& job) { return twi::finish_job<AvrPort>(g_reader, job, g_stats); }
void start_before_tick(uint16_t lead_us) { detail::clock_set_pre_tick((uint16_t)(lead_us * clock::kTicksPerUs)); }

void init(uint32_t clock_hz) {
  PORTD |= (1 << PD0) | (1 << PD1);  // internal pull-ups (the GY-80 board has its own too)
  TWSR = 0;                          // prescaler 1
  g_twbr = twi::bit_rate_register(F_CPU, clock_hz);
  TWBR = g_twbr;
  TWCR = (1 << TWEN);
}

void recover_bus() {
  twi::settle_jobs<AvrPort>(g_reader);
  g_polling = true;
  TWCR = 0;  // hand the pins back to the port logic
  AvrBusLines lines;
  twi::recover_bus(lines);
  PORTD |= (1 << PD0) | (1 << PD1);
  DDRD &= (uint8_t) ~((1 << PD0) | (1 << PD1));
  TWBR = g_twbr;
  TWCR = (1 << TWEN);
  g_polling = false;
  ++g_stats.recoveries;
}

}  // namespace i2c
}  // namespace hal

// One step of the queued reads per TWINT (twi_async.h).
ISR(TWI_vect) { hal::g_reader.on_interrupt(); }
