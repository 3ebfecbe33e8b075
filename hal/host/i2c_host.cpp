// SPDX-License-Identifier: BSD-3-Clause
// An emulated ATmega TWI unit (TWCR/TWSR/TWDR semantics) with device models on the bus, driven
// by the same master state machine as the AVR (hal/common/twi_master.h).
#include <string>

#include "fake_hal.h"
#include "hal/clock.h"
#include "hal/i2c.h"
#include "host_internal.h"
#include "i2c_backend.h"
#include "twi_async.h"
#include "twi_master.h"

namespace hal {
namespace {

using fake::I2cDevice;
enum class Phase { kIdle, kStarted, kWriting, kReading, kRejected };

struct Bus {
  I2cDevice* devices[128] = {};
  bool stuck = false;
  bool stuck_permanent = false;  // a shorted line: recovery cannot free it
  uint32_t clock_hz = 400000;
  std::string recovery_trace;
  i2c::Stats stats = {};
  // TWI unit state
  bool enabled = false;
  bool twint = false;
  uint8_t status = 0xF8;
  uint8_t data = 0;
  Phase phase = Phase::kIdle;
  I2cDevice* current = nullptr;
};
Bus g_bus;

uint32_t byte_ticks() { return (uint32_t)(9ull * clock::kTickHz / g_bus.clock_hz); }
void spend(uint32_t ticks) { fake::clock_advance_ticks(ticks); }

struct HostTwiRegs {
  uint8_t control() {
    if (g_bus.stuck) spend(clock::kTicksPerUs);  // the CPU spins; time passes
    return (uint8_t)((g_bus.twint ? twi::kTwint : 0) | (g_bus.enabled ? twi::kTwen : 0));
  }
  void control(uint8_t v) {
    Bus& b = g_bus;
    if (!(v & twi::kTwen)) {  // unit off: lines released, state forgotten
      b.enabled = false;
      b.twint = false;
      b.phase = Phase::kIdle;
      b.current = nullptr;
      b.status = 0xF8;
      return;
    }
    b.enabled = true;
    if (!(v & twi::kTwint)) return;  // writing TWINT = 0 starts nothing
    b.twint = false;
    if (b.stuck) return;  // SCL held low: nothing ever completes
    if (v & twi::kTwsto) {
      if (b.current) b.current->on_stop();
      b.current = nullptr;
      b.phase = Phase::kIdle;
      b.status = 0xF8;
      spend(byte_ticks() / 9);
      return;  // TWINT is not set after a STOP, and TWSTO reads back 0 at once
    }
    if (v & twi::kTwsta) {
      b.status = (b.phase == Phase::kIdle) ? twi::kStart : twi::kRepeatedStart;
      b.phase = Phase::kStarted;
      b.current = nullptr;
      b.twint = true;
      spend(byte_ticks() / 9);
      return;
    }
    spend(byte_ticks());
    switch (b.phase) {
      case Phase::kStarted: {
        bool read = b.data & 1;
        I2cDevice* dev = b.devices[b.data >> 1];
        bool ack = dev && dev->on_start(read);
        b.current = ack ? dev : nullptr;
        b.status = read ? (ack ? twi::kSlaRAck : twi::kSlaRNack) : (ack ? twi::kSlaWAck : twi::kSlaWNack);
        b.phase = ack ? (read ? Phase::kReading : Phase::kWriting) : Phase::kRejected;
        break;
      }
      case Phase::kWriting:  // a device detached mid-transfer no longer acknowledges
        b.status = (b.current && b.current->on_write(b.data)) ? twi::kDataTxAck : twi::kDataTxNack;
        break;
      case Phase::kReading: {
        bool ack = v & twi::kTwea;
        b.data = b.current ? b.current->on_read(ack) : 0xFF;  // nobody drives SDA: reads high
        b.status = ack ? twi::kDataRxAck : twi::kDataRxNack;
        break;
      }
      case Phase::kIdle:
      case Phase::kRejected:
        b.status = twi::kBusErrorStatus;  // data phase with nobody addressed
        break;
    }
    b.twint = true;
  }
  uint8_t status() { return g_bus.status; }
  uint8_t data() { return g_bus.data; }
  void data(uint8_t v) { g_bus.data = v; }
  uint32_t now_ticks() { return clock::now_ticks(); }
};

struct HostBusLines {
  bool scl = true, sda = true;
  void note(char c) { g_bus.recovery_trace.push_back(c); }
  void scl_low() {
    if (scl) {
      scl = false;
      note('c');
    }
  }
  void scl_release() {
    if (!scl) {
      scl = true;
      note('C');
    }
  }
  void sda_low() {
    if (sda) {
      sda = false;
      note('d');
    }
  }
  void sda_release() {
    if (!sda) {
      sda = true;
      note('D');
    }
  }
  void half_period_delay() { clock::delay_us(5); }
};

HostTwiRegs g_regs;
twi::AsyncReader<HostTwiRegs> g_reader(g_regs);

// The host's "interrupt": the emulated unit completes each step at once, so the state machine is
// stepped while TWINT is set (a stuck bus never sets it: the caller's deadline then ends it).
struct HostPort {
  struct Guard {
    Guard() {}  // user-provided: a scope guard, not an unused variable
  };
  static uint32_t now_ticks() { return clock::now_ticks(); }
  static void service(twi::AsyncReader<HostTwiRegs>& reader) {
    while (reader.running() && (g_regs.control() & twi::kTwint)) reader.on_interrupt();
  }
};

}  // namespace

namespace detail {
i2c::Status i2c_transfer(uint8_t address, const uint8_t* w, uint8_t wl, uint8_t* r, uint8_t rl, uint16_t timeout_us) {
  twi::settle_jobs<HostPort>(g_reader);
  twi::Master<HostTwiRegs> m(g_regs);
  return count_status(g_bus.stats, m.transfer(address, w, wl, r, rl, timeout_us));
}
i2c::Stats& i2c_stats() { return g_bus.stats; }
}  // namespace detail

namespace fake {
void i2c_attach(uint8_t address, I2cDevice* device) {
  if (address < 128) g_bus.devices[address] = device;
}
void i2c_detach(uint8_t address) {
  if (address < 128) {
    if (g_bus.current == g_bus.devices[address]) g_bus.current = nullptr;
    g_bus.devices[address] = nullptr;
  }
}
void i2c_set_bus_stuck(bool stuck, bool permanent) {
  g_bus.stuck = stuck;
  g_bus.stuck_permanent = stuck && permanent;
}
std::string i2c_recovery_trace() { return g_bus.recovery_trace; }
uint32_t i2c_byte_ticks() { return byte_ticks(); }
namespace detail {
void reset_i2c() {
  g_bus = Bus();
  g_reader.reset();
}
}  // namespace detail
}  // namespace fake

namespace i2c {

bool queue_read(ReadJob& job, uint8_t address, uint8_t reg, uint8_t* data, uint8_t length, uint16_t timeout_us) {
  return twi::queue_job<HostPort>(g_reader, job, address, reg, data, length, timeout_us);
}
void start_queued() { twi::start_jobs<HostPort>(g_reader); }
Status finish(ReadJob& job) { return twi::finish_job<HostPort>(g_reader, job, g_bus.stats); }
void start_before_tick(uint16_t) {}  // no concurrency on the host: the reads run at finish()

void init(uint32_t clock_hz) {
  g_bus.clock_hz = clock_hz ? clock_hz : 400000;
  g_regs.control(twi::kTwen);
}

void recover_bus() {
  twi::settle_jobs<HostPort>(g_reader);
  g_regs.control(0);
  g_bus.recovery_trace.clear();
  HostBusLines lines;
  twi::recover_bus(lines);
  // Every slave saw the STOP; one that was holding the bus lets go of it.
  g_bus.stuck = g_bus.stuck_permanent;
  for (I2cDevice* d : g_bus.devices) {
    if (d) d->on_stop();
  }
  g_regs.control(twi::kTwen);
  ++g_bus.stats.recoveries;
}

}  // namespace i2c
}  // namespace hal
