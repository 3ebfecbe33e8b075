// SPDX-License-Identifier: BSD-3-Clause
// i2c.h - TWI (I2C) master on SDA = PD1 (pin 20), SCL = PD0 (pin 21).
//
// Every transfer carries a deadline and returns a Status; none can hang the loop. After a
// timeout or bus error the TWI unit is reset; recover_bus() additionally clocks a stuck slave
// free (9 SCL pulses, then STOP), for callers that see repeated failures.
#pragma once

#include <stdint.h>

namespace hal {
namespace i2c {

enum class Status : uint8_t {
  kOk = 0,
  kAddressNack,      // no device answered its address
  kDataNack,         // the device refused a data byte
  kTimeout,          // the deadline passed (SCL held low, lost interrupt, dead bus)
  kBusError,         // illegal START/STOP seen by the hardware
  kArbitrationLost,  // another master, or noise on SDA
  kBadArgument,      // zero length or an address above 0x7F
};

// Default deadline for one transfer: generous against the ~22.5 us a byte at 400 kHz, yet short
// enough that a dead sensor costs a fraction of one 10 ms loop.
constexpr uint16_t kDefaultTimeoutUs = 2000;

struct Stats {
  uint16_t transfers;
  uint16_t address_nacks;
  uint16_t data_nacks;
  uint16_t timeouts;
  uint16_t bus_errors;  // bus errors and arbitration losses
  uint16_t recoveries;  // recover_bus() calls
};

// clock_hz: SCL frequency, 400000 for the GY-80 sensors. Enables the internal pull-ups too.
void init(uint32_t clock_hz);

// 7-bit address. write: START, SLA+W, data..., STOP.
Status write(uint8_t address, const uint8_t* data, uint8_t length, uint16_t timeout_us = kDefaultTimeoutUs);
// START, SLA+R, length bytes (ACK all but the last), STOP.
Status read(uint8_t address, uint8_t* data, uint8_t length, uint16_t timeout_us = kDefaultTimeoutUs);
// Register-style access: START, SLA+W, reg, repeated START, SLA+R, length bytes, STOP.
Status read_registers(uint8_t address, uint8_t reg, uint8_t* data, uint8_t length,
                      uint16_t timeout_us = kDefaultTimeoutUs);
Status write_register(uint8_t address, uint8_t reg, uint8_t value, uint16_t timeout_us = kDefaultTimeoutUs);

// ---- queued reads, run by the TWI interrupt while the CPU computes ---------------------------
// A register read (START, SLA+W, reg, repeated START, SLA+R, length bytes, ACK all but the last)
// owned by the caller, who keeps it and its buffer alive until finish() returned. Queued reads
// run in order, chained by repeated STARTs, with one STOP after the last; a blocking call waits
// for the queue first. On the host the same state machine runs over the emulated unit, at
// start_queued() or finish() (no concurrency there: same logic, same counters).
constexpr uint8_t kReadQueueSlots = 4;
struct ReadJob {
  enum State : uint8_t { kIdle, kQueued, kDone, kAborted };
  uint8_t address;  // 7-bit
  uint8_t reg;
  uint8_t* data;
  uint8_t length;  // >= 1
  // Set by the HAL:
  uint16_t timeout_us;
  uint32_t deadline_ticks;
  volatile State state;  // kDone: status holds the outcome; kAborted: never sent (see finish)
  volatile Status status;
};
// False (and nothing queued) on a bad argument or a full queue. The bus starts at the next
// start_queued() or finish(); each job's deadline counts from the end of the one before it.
bool queue_read(ReadJob& job, uint8_t address, uint8_t reg, uint8_t* data, uint8_t length,
                uint16_t timeout_us = kDefaultTimeoutUs);
// Puts the queue on the bus if it is not running (interrupts off inside; callable from an ISR).
void start_queued();
// Starts the queue if needed and waits until the job ended or its deadline passed; a passed
// deadline resets the unit (as a polled timeout does) and ends every job behind it unsent. The
// outcome counts in stats() as a blocking transfer would; a job that was never sent (behind a
// bus fault or a timeout) returns kTimeout or the fault and counts nothing.
Status finish(ReadJob& job);
// Starts the queued reads this long before every loop tick (Timer5 compare B on the AVR), so
// they are on the wire while the previous iteration finishes or the CPU sleeps. 0: off. Call
// after clock::start_tick(). A no-op on the host.
void start_before_tick(uint16_t lead_us);

// Releases a bus held by a slave stuck mid-byte: TWI off, SCL toggled 9 times at about 100 kHz
// with SDA released, a STOP condition, TWI on again.
void recover_bus();

Stats stats();
const char* status_name(Status status);  // in program memory

}  // namespace i2c
}  // namespace hal
