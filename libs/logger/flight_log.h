// SPDX-License-Identifier: BSD-3-Clause
// flight_log.h - the log writer: records into a ring of 512-byte blocks, blocks streamed to a
// pre-allocated contiguous file a slice per loop iteration.
//
// open() (start-up, blocking, before the loop and the watchdog): card, file system, a new
// LOGnnnnn.BIN, optional pre-erase, the schema blocks, then a CMD25 stream over the file.
// In the loop: append() copies a record into the block being filled (a full block is sealed:
// header and CRC) and never touches the bus; step(now_us) moves at most bytes_per_step SPI bytes
// (part of a block, or a few busy polls) and never waits. While the card is busy (a write stall)
// sealed blocks wait in the ring; when the ring is full, records are dropped and counted and the
// loop keeps its period. Every block the card accepted and finished programming is on the card
// as a block of the file: a power cut loses only what was still in RAM.
//
// Card errors (absent at start-up, pulled, a busy past the deadline) stop the log: state says
// why, the counters say how much was dropped. The file is full: the stream is stopped cleanly.
#pragma once

#include <stdint.h>

#include "fat_volume.h"
#include "log_format.h"
#include "sd_spi_card.h"

namespace logger {

struct LogConfig {
  SdConfig sd;
  uint32_t file_blocks = 65536;    // 32 MiB: 75 min at 100 Hz (7 rows a block)
  uint32_t min_file_blocks = 256;  // 128 KiB: less free contiguous space than this is "card full"
  bool pre_erase = false;          // erase the file's blocks first (no stale data, faster writes on some cards)
  uint16_t bytes_per_step = 160;   // SPI bytes per step(): a 512-byte block over 4 iterations
  // Making the file (directory, FAT scan, chain) must end within this; past it the log is off
  // (fat_error() kTooSlow) and the boot goes on: the board never waits on a slow card.
  uint16_t open_budget_ms = 5000;
};

enum class LogState : uint8_t {
  kOff,        // not opened
  kCardError,  // card absent or failed at start-up (sd_error())
  kNoVolume,   // no usable FAT16/FAT32 file system, or no space (fat_error())
  kLogging,
  kClosing,  // close() asked: the last blocks go out, then the stop token
  kClosed,
  kFull,    // the file is full: stopped cleanly, later records dropped
  kFailed,  // the card failed while logging (sd_error()): later records dropped
};
const char* log_state_name(LogState s);

struct LogCounters {
  uint32_t records;           // appended and kept
  uint32_t rows_dropped;      // ROW records not kept (ring full, card failed, file full)
  uint32_t optional_skipped;  // append_optional() records left out while the card was behind
  uint32_t records_dropped;   // all records not kept
  uint32_t blocks_written;    // blocks the card accepted (schema included)
  uint8_t ring_max;           // most sealed blocks waiting at once
};

class FlightLog {
 public:
  // ring: ring_blocks x 512 bytes, owned by the caller. One of them doubles as the file system's
  // scratch buffer during open().
  FlightLog(uint8_t* ring, uint8_t ring_blocks) : ring_(ring), ring_blocks_(ring_blocks) {}

  LogState open(const LogConfig& config, MicrosClock clock, uint32_t session_seed);
  bool append(const void* record, uint8_t length);
  // A record that yields to the rows (the 10 Hz HGT): kept only while no sealed block is waiting
  // for the card, so during a card stall the ring's room goes to ROW records and a 200 ms stall
  // still loses no row. False: not kept (the caller may offer it again next iteration);
  // counters().optional_skipped counts those refusals.
  bool append_optional(const void* record, uint8_t length);
  void step(uint32_t now_us);
  // Seals the partial block; step() then writes the rest and stops the stream (state kClosed).
  void close();
  // Seals the partial block and runs step() until the ring is empty (or timeout): start-up and tests.
  bool flush_blocking(uint32_t timeout_ms);

  // The ring's last block lent out as working memory (firmware: a disarmed field calibration's
  // sums, docs/calibration.md) while the log goes on in the others: the blocks holding records
  // move to the front of the ring first (at most a few 512-byte copies, once). Null when every
  // block holds records (a card stall) or the ring has fewer than 3 blocks. give_back(): the whole
  // ring again (the lender must not touch the block after it; open() takes it back too).
  uint8_t* lend_block();
  void give_back();
  bool lent() const { return lent_; }

  LogState state() const { return state_; }
  bool logging() const { return state_ == LogState::kLogging; }
  SdError sd_error() const { return card_.last_error(); }
  FatError fat_error() const { return fat_error_; }
  const LogFile& file() const { return file_; }
  uint32_t open_us() const { return open_us_; }  // how long the last open() took
  const LogCounters& counters() const { return counters_; }
  const SdCounters& card_counters() const { return card_.counters(); }
  uint8_t queued_blocks() const { return queued_; }
  uint32_t session() const { return session_; }

 private:
  uint8_t* block(uint8_t i) { return ring_ + (uint16_t)i * format::kBlockBytes; }
  void seal();
  void drop(const void* record);
  uint8_t blocks_in_use() const;
  void compact(uint8_t in_use);
  LogState open_file(const LogConfig& config, MicrosClock clock, uint32_t session_seed, uint32_t t0);

  uint8_t* ring_;
  uint8_t ring_blocks_;
  SdSpiCard card_;
  FatVolume volume_;
  FatError fat_error_ = FatError::kNone;
  LogFile file_ = {};
  LogConfig config_;
  MicrosClock clock_ = nullptr;
  LogState state_ = LogState::kOff;
  uint32_t session_ = 0;
  uint32_t open_us_ = 0;
  uint32_t next_sequence_ = 0;  // of the block being filled
  uint8_t send_ = 0;            // oldest sealed block
  uint8_t queued_ = 0;          // sealed blocks waiting
  uint16_t used_ = 0;           // payload bytes in the block being filled
  uint8_t flags_ = 0;           // of the block being filled
  bool lent_ = false;           // the last block is lent out (ring_blocks_ is one less)
  LogCounters counters_ = {};
};

}  // namespace logger
