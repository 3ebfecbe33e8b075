// SPDX-License-Identifier: BSD-3-Clause
// storage.h - versioned, CRC-checked records in the EEPROM: the one place the firmware keeps
// what must survive a power cycle (the field calibration now, the MAVLink parameter store
// later). Each user declares a Record (where, what, which layout) and keeps its data in a plain
// struct it owns; this module only moves bytes and checks them.
//
// On the EEPROM a record is  id, version, size (2 bytes, little-endian), data, CRC-16 (2 bytes)
// with the CRC-16/CCITT (poly 0x1021, init 0xFFFF) over everything before it. load() hands back
// the data only when id, version and size match the Record and the CRC passes; otherwise the
// caller keeps its defaults and says why (status_name()). So a new layout (a changed struct: bump
// its version), a blank chip, a torn write and flipped bits all fall back to the defaults.
//
// Writes are wear-aware: only cells whose value differs are written (hal::eeprom::update), and
// the Writer spreads a record over the loop, one changed byte per iteration once the previous
// cell is done (3.4 ms each), so saving never blocks the loop or trips the watchdog. While a
// Writer runs the record on the chip is inconsistent: a power loss then gives "bad-crc" and the
// defaults at the next start, never a half-old, half-new calibration.
#pragma once

#include <stdint.h>

namespace storage {

struct Record {
  uint16_t address;  // first EEPROM byte of the record
  uint8_t id;        // what the record holds (1..254; 0 and 0xFF are what erased/zeroed cells read)
  uint8_t version;   // layout version of the data struct
  uint16_t size;     // bytes of data (sizeof the struct)
};
constexpr uint16_t kHeaderBytes = 4;
constexpr uint16_t kCrcBytes = 2;
// EEPROM bytes a record occupies.
constexpr uint16_t footprint(Record r) { return (uint16_t)(r.size + kHeaderBytes + kCrcBytes); }
constexpr uint32_t end_of(Record r) { return (uint32_t)r.address + footprint(r); }
// For static_asserts over the layout: records inside the chip and apart from each other.
constexpr bool fits(Record r, uint16_t eeprom_bytes) { return r.id != 0 && r.id != 0xFF && end_of(r) <= eeprom_bytes; }
constexpr bool disjoint(const Record& a, const Record& b) { return end_of(a) <= b.address || end_of(b) <= a.address; }

enum class Status : uint8_t {
  kOk,
  kBlank,       // never written (erased cells)
  kNewLayout,   // another id, version or size at that address: written by another layout
  kBadCrc,      // header right, contents damaged (torn write, worn or flipped cells)
  kOutOfRange,  // the record does not fit the EEPROM
};
// "ok", "blank", "new-layout", "bad-crc", "out-of-range", in program memory.
const char* status_name(Status status);

// Copies the record's data into `data` (size bytes) only if the status is kOk; otherwise
// `data` is untouched, so it still holds the caller's defaults.
Status load(Record record, void* data);
// Writes the whole record at once, blocking ~3.4 ms per changed byte: for start-up and host
// tools, never in the loop (use a Writer). False if it does not fit.
bool save_blocking(Record record, const void* data);
// CRC-16/CCITT (init 0xFFFF) of a record's header and data as it would be stored.
uint16_t record_crc(Record record, const void* data);
// The record's bytes as they lie in the EEPROM (footprint() of them), for host tools that
// prepare an EEPROM image (the simulator's, a test's).
void encode(Record record, const void* data, uint8_t* out);

// Saves a record a byte at a time from the loop.
class Writer {
 public:
  // Starts (or restarts) writing `data` as `record`. `data` must stay alive until !busy(); if it
  // changes meanwhile the write notices at the end and goes round again. False if it does not fit.
  bool begin(Record record, const void* data);
  // Once per loop iteration: when the EEPROM is ready, skips up to kScanBytes cells that already
  // hold their value and writes the first that does not (a few microseconds; the chip then works
  // on its own for 3.4 ms). Returns busy().
  bool step();
  bool busy() const { return data_ != nullptr; }
  uint16_t cells_written() const { return cells_written_; }  // since begin()
  static constexpr uint8_t kScanBytes = 16;

 private:
  uint8_t byte_at(uint16_t offset) const;

  Record record_ = {0, 0, 0, 0};
  const uint8_t* data_ = nullptr;
  uint16_t offset_ = 0;
  uint16_t crc_ = 0;
  uint16_t cells_written_ = 0;
};

}  // namespace storage
