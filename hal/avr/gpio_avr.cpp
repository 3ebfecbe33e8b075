// SPDX-License-Identifier: BSD-3-Clause
#include <avr/io.h>
#include <util/atomic.h>

#include "hal/gpio.h"

namespace hal {
namespace gpio {
namespace {
// PINx addresses (data space); DDRx is PINx + 1 and PORTx is PINx + 2 on every ATmega2560 port.
// Ports H..L sit above the I/O space, so their read-modify-writes are never single instructions
// and every write below is done with interrupts off.
constexpr uint16_t kPinAddress[] = {0x20, 0x23, 0x26, 0x29, 0x2C, 0x2F, 0x32, 0x100, 0x103, 0x106, 0x109};

inline volatile uint8_t& reg(Pin pin, uint8_t offset) {
  return *(volatile uint8_t*)(kPinAddress[(uint8_t)pin.port] + offset);
}
}  // namespace

void set_mode(Pin pin, Mode mode) {
  uint8_t mask = (uint8_t)(1u << pin.bit);
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    volatile uint8_t& ddr = reg(pin, 1);
    volatile uint8_t& port = reg(pin, 2);
    if (mode == Mode::kOutput) {
      ddr |= mask;
    } else {
      ddr &= (uint8_t)~mask;
      if (mode == Mode::kInputPullup) {
        port |= mask;
      } else {
        port &= (uint8_t)~mask;
      }
    }
  }
}

void write(Pin pin, bool high) {
  uint8_t mask = (uint8_t)(1u << pin.bit);
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    volatile uint8_t& port = reg(pin, 2);
    if (high) {
      port |= mask;
    } else {
      port &= (uint8_t)~mask;
    }
  }
}

bool read(Pin pin) { return reg(pin, 0) & (uint8_t)(1u << pin.bit); }

// Writing a one to PINx toggles the output latch in hardware: atomic by itself.
void toggle(Pin pin) { reg(pin, 0) = (uint8_t)(1u << pin.bit); }

}  // namespace gpio
}  // namespace hal
