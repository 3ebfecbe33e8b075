// SPDX-License-Identifier: BSD-3-Clause
#include "storage.h"

#include <string.h>

#include "crc.h"
#include "hal/eeprom.h"
#include "hal/progmem.h"

namespace storage {
namespace {

constexpr uint16_t kCrcInit = 0xFFFF;  // not XMODEM's 0: a zeroed record must not pass

void header_of(Record r, uint8_t h[kHeaderBytes]) {
  h[0] = r.id;
  h[1] = r.version;
  h[2] = (uint8_t)r.size;
  h[3] = (uint8_t)(r.size >> 8);
}

bool in_range(Record r) { return end_of(r) <= hal::eeprom::kSizeBytes; }

}  // namespace

namespace {
const char kOk[] PROGMEM = "ok";
const char kBlank[] PROGMEM = "blank";
const char kNewLayout[] PROGMEM = "new-layout";
const char kBadCrc[] PROGMEM = "bad-crc";
const char kOutOfRange[] PROGMEM = "out-of-range";
const char* const kStatusNames[] PROGMEM = {kOk, kBlank, kNewLayout, kBadCrc, kOutOfRange};
}  // namespace

const char* status_name(Status s) { return progmem_name(kStatusNames, (uint8_t)s); }

uint16_t record_crc(Record r, const void* data) {
  uint8_t h[kHeaderBytes];
  header_of(r, h);
  uint16_t crc = logger::crc16_update(kCrcInit, h, kHeaderBytes);
  return logger::crc16_update(crc, (const uint8_t*)data, r.size);
}

Status load(Record r, void* data) {
  if (!in_range(r)) return Status::kOutOfRange;
  uint8_t want[kHeaderBytes], have[kHeaderBytes];
  header_of(r, want);
  hal::eeprom::read(r.address, have, kHeaderBytes);
  if (memcmp(want, have, kHeaderBytes) != 0) {
    bool erased = true;
    for (uint8_t b : have) erased = erased && b == 0xFF;
    return erased ? Status::kBlank : Status::kNewLayout;
  }
  // Check the CRC a byte at a time straight from the chip, so a damaged record never reaches
  // `data` and no buffer of the record's size is needed.
  uint16_t crc = logger::crc16_update(kCrcInit, have, kHeaderBytes);
  for (uint16_t i = 0; i < r.size; ++i) {
    uint8_t b;
    hal::eeprom::read((uint16_t)(r.address + kHeaderBytes + i), &b, 1);
    crc = logger::crc16_update(crc, &b, 1);
  }
  uint8_t stored[kCrcBytes];
  hal::eeprom::read((uint16_t)(r.address + kHeaderBytes + r.size), stored, kCrcBytes);
  if (crc != (uint16_t)(stored[0] | (stored[1] << 8))) return Status::kBadCrc;
  hal::eeprom::read((uint16_t)(r.address + kHeaderBytes), data, r.size);
  return Status::kOk;
}

void encode(Record r, const void* data, uint8_t* out) {
  header_of(r, out);
  memcpy(out + kHeaderBytes, data, r.size);
  const uint16_t crc = record_crc(r, data);
  out[kHeaderBytes + r.size] = (uint8_t)crc;
  out[kHeaderBytes + r.size + 1] = (uint8_t)(crc >> 8);
}

bool save_blocking(Record r, const void* data) {
  if (!in_range(r)) return false;
  uint8_t h[kHeaderBytes];
  header_of(r, h);
  const uint16_t crc = record_crc(r, data);
  const uint8_t c[kCrcBytes] = {(uint8_t)crc, (uint8_t)(crc >> 8)};
  return hal::eeprom::update(r.address, h, kHeaderBytes) &&
         hal::eeprom::update((uint16_t)(r.address + kHeaderBytes), data, r.size) &&
         hal::eeprom::update((uint16_t)(r.address + kHeaderBytes + r.size), c, kCrcBytes);
}

bool Writer::begin(Record r, const void* data) {
  if (!in_range(r) || data == nullptr) return false;
  record_ = r;
  data_ = (const uint8_t*)data;
  offset_ = 0;
  crc_ = record_crc(r, data);
  cells_written_ = 0;
  return true;
}

uint8_t Writer::byte_at(uint16_t offset) const {
  if (offset < kHeaderBytes) {
    uint8_t h[kHeaderBytes];
    header_of(record_, h);
    return h[offset];
  }
  offset = (uint16_t)(offset - kHeaderBytes);
  if (offset < record_.size) return data_[offset];
  return offset == record_.size ? (uint8_t)crc_ : (uint8_t)(crc_ >> 8);
}

bool Writer::step() {
  if (!data_ || !hal::eeprom::ready()) return busy();
  const uint16_t total = footprint(record_);
  for (uint8_t n = 0; n < kScanBytes; ++n) {
    if (offset_ >= total) {
      // The data changed while it was being written: its CRC is not the one written. Again.
      const uint16_t now = record_crc(record_, data_);
      if (now != crc_) {
        crc_ = now;
        offset_ = 0;
        return true;
      }
      data_ = nullptr;
      return false;
    }
    const uint16_t address = (uint16_t)(record_.address + offset_);
    const uint8_t want = byte_at(offset_++);
    uint8_t have;
    hal::eeprom::read(address, &have, 1);
    if (have != want) {
      hal::eeprom::update(address, &want, 1);
      ++cells_written_;
      return true;
    }
  }
  return true;
}

}  // namespace storage
