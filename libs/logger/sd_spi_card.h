// SPDX-License-Identifier: BSD-3-Clause
// sd_spi_card.h - an SD card in SPI mode (SdFat's SdSpiCard in spirit), from the SD Physical
// Layer Simplified Specification chapter 7: power-up clocks at <= 400 kHz, CMD0, CMD8, ACMD41,
// CMD58 (SDSC: byte addresses, SDHC/SDXC: block addresses), then the run clock (8 MHz).
//
// Two ways to write: blocking single blocks (CMD24, for the file system at start-up) and a
// non-blocking CMD25 stream for the log, whose step() moves at most a given number of bytes and
// never waits: the 512 data bytes of a block go out over several calls, the card's busy time
// after each block is polled a byte at a time. Every wait has a deadline; an absent or pulled
// card shows up as an error (counted), never as a hang. Chip select is SS 53 (PB0).
#pragma once

#include <stdint.h>

namespace logger {

// A free-running microsecond clock (hal::clock::now_us on the target) for the blocking calls.
typedef uint32_t (*MicrosClock)();

enum class SdError : uint8_t {
  kNone = 0,
  kNoCard,           // no answer to CMD0: no card, or not an SD card
  kCmd8,             // CMD8 echo wrong: a voltage range the card cannot take
  kInitTimeout,      // ACMD41 still idle after 1 s
  kOcr,              // CMD58 failed
  kCommand,          // a command answered with an error bit in R1
  kResponse,         // no R1 within the 8-byte NCR window
  kReadTimeout,      // no start token within 100 ms (spec 4.6.2.1)
  kReadToken,        // a data error token instead of the start token
  kReadCrc,          // data CRC mismatch (CRC mode only)
  kWriteRejected,    // data response: CRC error or write error
  kWriteNoResponse,  // no data response after a block (card gone)
  kBusyTimeout,      // busy longer than the write deadline
  kNotReady,         // call out of order (not initialised, stream not open)
};
// A short name for the console (program memory on the AVR).
const char* sd_error_name(SdError e);

struct SdConfig {
  uint32_t init_clock_hz = 250000;  // <= 400 kHz during identification (spec 4.2)
  uint32_t run_clock_hz = 8000000;  // F_CPU / 2
  bool crc = false;                 // CMD59: the card checks command and data CRCs
  // Write busy allowed per block: the spec gives 250 ms (SDSC/SDHC) and 500 ms (SDXC) as the
  // timeout after which a card has failed; stalls up to this are waited out (not waited for).
  uint16_t write_timeout_ms = 600;
};

struct SdCounters {
  uint16_t errors;  // calls that returned an error
  uint16_t busy_timeouts;
  uint16_t write_rejects;
  uint32_t max_busy_us;  // longest busy period seen after a streamed block
};

class SdSpiCard {
 public:
  static constexpr uint16_t kBlockBytes = 512;

  // Blocking, for start-up: identification and the switch to the run clock. The clock is kept
  // for the deadlines of the other blocking calls.
  SdError init(const SdConfig& config, MicrosClock clock);
  bool initialised() const { return initialised_; }
  bool high_capacity() const { return high_capacity_; }  // block addressing (SDHC/SDXC)

  SdError read_block(uint32_t block, uint8_t* data);
  SdError write_block(uint32_t block, const uint8_t* data);
  // Erase of blocks first..last (CMD32, CMD33, CMD38), waits the busy out (deadline 10 s).
  SdError erase(uint32_t first, uint32_t last);

  // ---- streaming (CMD25) -------------------------------------------------------------------
  enum class Step : uint8_t {
    kIdle,      // no stream open
    kReady,     // waiting for the next block
    kSending,   // a block is partly sent: call again with the same data
    kAccepted,  // the card took the block (its data response said so): the buffer is free
    kBusy,      // the card is programming; poll again later
    kStopped,   // the stop token's busy is over, the stream is closed
    kError,     // see last_error(); the stream is closed
  };
  // Sends CMD25 for first_block (blocking for the R1 only, a few bytes).
  SdError stream_begin(uint32_t first_block);
  // One slice of work, at most max_bytes SPI bytes: sends (part of) `block` when the card is
  // ready (block may be null to only poll), or polls the busy (16 bytes at most). data_crc is the block's CRC16,
  // sent in CRC mode (the log computes it anyway).
  Step stream_step(const uint8_t* block, uint16_t data_crc, uint32_t now_us, uint16_t max_bytes);
  // Asks for the stop token to be sent at the next step (the stream then ends with kStopped).
  void stream_stop() { stop_requested_ = true; }
  bool streaming() const { return stream_ != Stream::kIdle; }

  SdError last_error() const { return last_error_; }
  const SdCounters& counters() const { return counters_; }

 private:
  enum class Stream : uint8_t { kIdle, kReady, kSending, kBusy, kStopBusy };
  void select();
  void deselect();
  uint8_t command(uint8_t index, uint32_t arg);
  uint8_t app_command(uint8_t index, uint32_t arg);
  bool wait_not_busy(uint32_t timeout_ms);
  SdError fail(SdError e);
  uint32_t address(uint32_t block) const { return high_capacity_ ? block : block * kBlockBytes; }
  Step stream_fail(SdError e);

  MicrosClock clock_ = nullptr;
  SdConfig config_;
  bool initialised_ = false;
  bool high_capacity_ = false;
  bool stop_requested_ = false;
  Stream stream_ = Stream::kIdle;
  uint16_t offset_ = 0;  // bytes of the current block sent (512 + 2 CRC bytes)
  uint32_t busy_since_us_ = 0;
  SdError last_error_ = SdError::kNone;
  SdCounters counters_ = {};
};

}  // namespace logger
