// SPDX-License-Identifier: BSD-3-Clause
// The parts of the HAL that are the same on the AVR and the host (strings live in flash on the
// AVR through hal/progmem.h).
#include "hal/esc_pwm.h"
#include "hal/i2c.h"
#include "hal/progmem.h"
#include "hal/system.h"
#include "hal/uart.h"
#include "i2c_backend.h"
#include "twi_master.h"

namespace hal {

namespace esc {
void write_us(const uint16_t pulse_us[kOutputCount]) {
  uint16_t t[kOutputCount];
  for (uint8_t i = 0; i < kOutputCount; ++i) {
    t[i] = pulse_us[i] > 0x7FFF ? 0xFFFF : (uint16_t)(pulse_us[i] * kTicksPerUs);
  }
  write_ticks(t);
}
}  // namespace esc

namespace uart {
uint16_t write(Port port, const char* text) {
  uint16_t len = 0;
  while (text[len]) ++len;
  return write(port, (const uint8_t*)text, len);
}

uint16_t write_P(Port port, const char* text) {
  uint16_t n = 0;
  for (;; ++text) {
    uint8_t c = pgm_read_byte(text);
    if (!c || write(port, &c, 1) != 1) break;
    ++n;
  }
  return n;
}
}  // namespace uart

namespace i2c {
Status write(uint8_t address, const uint8_t* data, uint8_t length, uint16_t timeout_us) {
  return detail::i2c_transfer(address, data, length, nullptr, 0, timeout_us);
}

Status read(uint8_t address, uint8_t* data, uint8_t length, uint16_t timeout_us) {
  return detail::i2c_transfer(address, nullptr, 0, data, length, timeout_us);
}

Status read_registers(uint8_t address, uint8_t reg, uint8_t* data, uint8_t length, uint16_t timeout_us) {
  if (length == 0) return detail::count_status(detail::i2c_stats(), Status::kBadArgument);
  return detail::i2c_transfer(address, &reg, 1, data, length, timeout_us);
}

Status write_register(uint8_t address, uint8_t reg, uint8_t value, uint16_t timeout_us) {
  uint8_t buf[2] = {reg, value};
  return detail::i2c_transfer(address, buf, 2, nullptr, 0, timeout_us);
}

Stats stats() { return detail::i2c_stats(); }

const char* status_name(Status status) {
  switch (status) {
    case Status::kOk: return PSTR("ok");
    case Status::kAddressNack: return PSTR("address-nack");
    case Status::kDataNack: return PSTR("data-nack");
    case Status::kTimeout: return PSTR("timeout");
    case Status::kBusError: return PSTR("bus-error");
    case Status::kArbitrationLost: return PSTR("arbitration-lost");
    case Status::kBadArgument: return PSTR("bad-argument");
  }
  return PSTR("?");
}
}  // namespace i2c

namespace system {
const char* reset_cause_name(uint8_t cause) {
  if (cause & kResetWatchdog) return PSTR("watchdog");
  if (cause & kResetBrownOut) return PSTR("brown-out");
  if (cause & kResetJtag) return PSTR("jtag");
  if (cause & kResetExternal) return PSTR("external");
  if (cause & kResetPowerOn) return PSTR("power-on");
  return PSTR("none");
}
}  // namespace system

}  // namespace hal
