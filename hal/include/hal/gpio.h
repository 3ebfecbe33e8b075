// SPDX-License-Identifier: BSD-3-Clause
// gpio.h - digital pins by port letter and bit, as in the ATmega2560 datasheet.
#pragma once

#include <stdint.h>

namespace hal {
namespace gpio {

enum class Port : uint8_t { A, B, C, D, E, F, G, H, J, K, L };
enum class Mode : uint8_t { kInput, kInputPullup, kOutput };

struct Pin {
  Port port;
  uint8_t bit;  // 0..7
};

void set_mode(Pin pin, Mode mode);
void write(Pin pin, bool high);
bool read(Pin pin);
void toggle(Pin pin);

}  // namespace gpio
}  // namespace hal
