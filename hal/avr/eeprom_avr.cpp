// SPDX-License-Identifier: BSD-3-Clause
#include <avr/eeprom.h>

#include "eeprom_range.h"
#include "hal/eeprom.h"

namespace hal {
namespace eeprom {

bool read(uint16_t address, void* data, uint16_t length) {
  if (!detail::eeprom_in_range(address, length)) return false;
  eeprom_read_block(data, (const void*)address, length);
  return true;
}

bool update(uint16_t address, const void* data, uint16_t length) {
  if (!detail::eeprom_in_range(address, length)) return false;
  eeprom_update_block(data, (void*)address, length);
  return true;
}

bool ready() { return eeprom_is_ready(); }

}  // namespace eeprom
}  // namespace hal
