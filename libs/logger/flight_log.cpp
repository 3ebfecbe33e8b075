// SPDX-License-Identifier: BSD-3-Clause
#include "flight_log.h"

#include <string.h>

#include "hal/progmem.h"

namespace logger {
namespace {
// A sealed block's SD data CRC is always 0: the CRC16 of a message followed by its own CRC
// (high byte first, CRC-16/XMODEM has no final XOR) is zero.
constexpr uint16_t kSealedBlockDataCrc = 0;
}  // namespace

const char* log_state_name(LogState s) {
  switch (s) {
    case LogState::kOff: return PSTR("off");
    case LogState::kCardError: return PSTR("card-error");
    case LogState::kNoVolume: return PSTR("no-volume");
    case LogState::kLogging: return PSTR("logging");
    case LogState::kClosing: return PSTR("closing");
    case LogState::kClosed: return PSTR("closed");
    case LogState::kFull: return PSTR("full");
    case LogState::kFailed: return PSTR("failed");
  }
  return PSTR("?");
}

LogState FlightLog::open(const LogConfig& config, MicrosClock clock, uint32_t session_seed) {
  const uint32_t t0 = clock();
  state_ = open_file(config, clock, session_seed, t0);
  open_us_ = clock() - t0;
  return state_;
}

LogState FlightLog::open_file(const LogConfig& config, MicrosClock clock, uint32_t session_seed, uint32_t t0) {
  config_ = config;
  clock_ = clock;
  counters_ = LogCounters();
  if (lent_) {  // a fresh start (host tests open the same log again): the borrower is gone
    ++ring_blocks_;
    lent_ = false;
  }
  send_ = queued_ = 0;
  used_ = 0;
  next_sequence_ = 0;
  fat_error_ = FatError::kNone;
  if (ring_blocks_ < 2) return state_ = LogState::kOff;
  if (card_.init(config.sd, clock) != SdError::kNone) return state_ = LogState::kCardError;
  uint8_t* scratch = block(0);
  fat_error_ = volume_.mount(card_, scratch);
  if (fat_error_ == FatError::kNone) {
    const Deadline deadline = {clock, t0, (uint32_t)(config.open_budget_ms * 1000UL)};
    fat_error_ = volume_.create_contiguous(card_, scratch, config.file_blocks, config.min_file_blocks, file_, deadline);
  }
  if (fat_error_ != FatError::kNone) {
    // Too slow is the card's (or its format's) fault, not a missing file system.
    const bool card = fat_error_ == FatError::kIo || fat_error_ == FatError::kTooSlow;
    return state_ = card ? LogState::kCardError : LogState::kNoVolume;
  }
  if (config.pre_erase && card_.erase(file_.first_block, file_.first_block + file_.block_count - 1) != SdError::kNone) {
    return state_ = LogState::kCardError;
  }
  session_ = session_seed ^ (file_.number * 2654435761UL);
  if (card_.stream_begin(file_.first_block) != SdError::kNone) return state_ = LogState::kCardError;
  state_ = LogState::kLogging;

  // The schema: one FMT record per record type, one COL record per column.
  flags_ = format::kBlockSchema;
  for (uint8_t r = 0; r < format::kRecordCount; ++r) {
    format::RecordSpec spec;
    memcpy_P(&spec, &format::kRecords[r], sizeof spec);
    format::FmtRecord fmt;
    fmt.type = format::kRecordFmt;
    fmt.record_type = spec.record_type;
    fmt.length = spec.length;
    fmt.columns = spec.column_count;
    memcpy(fmt.name, spec.name, sizeof fmt.name);
    append(&fmt, sizeof fmt);
    for (uint8_t c = 0; c < spec.column_count; ++c) {
      format::ColumnSpec column;
      memcpy_P(&column, &spec.columns[c], sizeof column);
      format::ColRecord col;
      col.type = format::kRecordCol;
      col.record_type = spec.record_type;
      col.index = c;
      col.storage = column.storage;
      col.scale = column.scale;
      memcpy(col.name, column.name, sizeof col.name);
      memcpy(col.unit, column.unit, sizeof col.unit);
      append(&col, sizeof col);
      if (queued_ + 1 >= ring_blocks_ && !flush_blocking(1000)) return state_;
    }
  }
  if (!flush_blocking(1000)) return state_;
  flags_ = 0;
  return state_;
}

void FlightLog::drop(const void* record) {
  ++counters_.records_dropped;
  if (*(const uint8_t*)record == format::kRecordRow) ++counters_.rows_dropped;
}

void FlightLog::seal() {
  format::seal_block(block((uint8_t)((send_ + queued_) % ring_blocks_)), flags_, used_, session_, next_sequence_,
                     counters_.rows_dropped);
  ++next_sequence_;
  ++queued_;
  if (queued_ > counters_.ring_max) counters_.ring_max = queued_;
  used_ = 0;
}

bool FlightLog::append(const void* record, uint8_t length) {
  if (state_ != LogState::kLogging) {  // (a uint8_t length always fits the 490-byte payload)
    drop(record);
    return false;
  }
  if (used_ + length > format::kPayloadBytes) {
    if (queued_ >= ring_blocks_) {  // no block to fill: the ring is full of sealed blocks
      drop(record);
      return false;
    }
    seal();
  }
  // The file's last block is the last one to fill.
  if (queued_ >= ring_blocks_ || next_sequence_ >= file_.block_count) {
    drop(record);
    return false;
  }
  memcpy(block((uint8_t)((send_ + queued_) % ring_blocks_)) + format::kHeaderBytes + used_, record, length);
  used_ = (uint16_t)(used_ + length);
  ++counters_.records;
  return true;
}

bool FlightLog::append_optional(const void* record, uint8_t length) {
  if (state_ == LogState::kLogging && queued_ > 0) {
    ++counters_.optional_skipped;
    return false;
  }
  return append(record, length);
}

void FlightLog::close() {
  if (state_ != LogState::kLogging) return;
  if (used_ && queued_ < ring_blocks_ && next_sequence_ < file_.block_count) seal();
  state_ = LogState::kClosing;
}

void FlightLog::step(uint32_t now_us) {
  if (state_ != LogState::kLogging && state_ != LogState::kClosing && state_ != LogState::kFull) return;
  const bool file_done = counters_.blocks_written >= file_.block_count;
  // Two calls at most: the second sends data when the first found the card's busy over.
  for (uint8_t call = 0; call < 2; ++call) {
    if ((file_done || state_ == LogState::kClosing) && queued_ == 0) card_.stream_stop();
    const uint8_t* data = queued_ ? block(send_) : nullptr;
    SdSpiCard::Step r = card_.stream_step(data, kSealedBlockDataCrc, now_us, config_.bytes_per_step);
    switch (r) {
      case SdSpiCard::Step::kAccepted:
        send_ = (uint8_t)((send_ + 1) % ring_blocks_);
        --queued_;
        ++counters_.blocks_written;
        if (counters_.blocks_written >= file_.block_count && state_ == LogState::kLogging) state_ = LogState::kFull;
        return;
      case SdSpiCard::Step::kReady:
        if (!queued_) return;
        continue;
      case SdSpiCard::Step::kStopped:
        if (state_ == LogState::kClosing) state_ = LogState::kClosed;
        return;
      case SdSpiCard::Step::kError: state_ = LogState::kFailed; return;
      case SdSpiCard::Step::kIdle:
      case SdSpiCard::Step::kSending:
      case SdSpiCard::Step::kBusy: return;
    }
  }
}

// The sealed blocks from send_ on and the one being filled (while the ring is live).
uint8_t FlightLog::blocks_in_use() const {
  if (state_ != LogState::kLogging && state_ != LogState::kClosing && state_ != LogState::kFull) return 0;
  return (uint8_t)(queued_ + (queued_ < ring_blocks_ ? 1 : 0));
}

namespace {
constexpr uint8_t kMaxLendRing = 8;
}  // namespace

// Moves the blocks in use to indices 0..in_use-1 in ring order (send_ becomes 0), so the ring can
// lose or regain its last block. A block is copied only onto an index no unmoved block sits on;
// a cycle of such (every unmoved block on another's index) parks one at index in_use, which is
// then free. The card reads block(send_) afresh each step, so a block it is part-way through
// moves with it.
void FlightLog::compact(uint8_t in_use) {
  uint8_t at[kMaxLendRing];  // where block k (in ring order) is now
  for (uint8_t k = 0; k < in_use; ++k) at[k] = (uint8_t)((send_ + k) % ring_blocks_);
  for (;;) {
    bool moved = false, left = false;
    for (uint8_t k = 0; k < in_use; ++k) {
      if (at[k] == k) continue;
      bool taken = false;
      for (uint8_t j = 0; j < in_use; ++j) taken = taken || (j != k && at[j] == k);
      if (taken) {
        left = true;
        continue;
      }
      memcpy(block(k), block(at[k]), format::kBlockBytes);
      at[k] = k;
      moved = true;
    }
    if (!left) break;
    if (!moved) {
      for (uint8_t k = 0; k < in_use; ++k) {
        if (at[k] == k) continue;
        memcpy(block(in_use), block(at[k]), format::kBlockBytes);
        at[k] = in_use;
        break;
      }
    }
  }
  send_ = 0;
}

uint8_t* FlightLog::lend_block() {
  if (lent_ || ring_blocks_ < 3 || ring_blocks_ > kMaxLendRing) return nullptr;
  const uint8_t in_use = blocks_in_use();
  if (in_use >= ring_blocks_) return nullptr;  // full of records: the card is behind
  compact(in_use);
  --ring_blocks_;
  lent_ = true;
  return block(ring_blocks_);
}

void FlightLog::give_back() {
  if (!lent_) return;
  compact(blocks_in_use());  // the lent block (now free) is the parking place if one is needed
  ++ring_blocks_;
  lent_ = false;
}

bool FlightLog::flush_blocking(uint32_t timeout_ms) {
  if (state_ == LogState::kLogging && used_ && queued_ < ring_blocks_ && next_sequence_ < file_.block_count) seal();
  const uint32_t t0 = clock_();
  while (queued_ && (state_ == LogState::kLogging || state_ == LogState::kClosing)) {
    step(clock_());
    if ((uint32_t)(clock_() - t0) > timeout_ms * 1000UL) return false;
  }
  return state_ == LogState::kLogging || state_ == LogState::kClosing || state_ == LogState::kFull;
}

}  // namespace logger
