// SPDX-License-Identifier: BSD-3-Clause
#include "sd_spi_card.h"

#include "crc.h"
#include "hal/gpio.h"
#include "hal/progmem.h"
#include "hal/spi.h"

namespace logger {
namespace {
const hal::gpio::Pin kSelectPin = {hal::gpio::Port::B, 0};  // SS 53 (hal/spi.h)

constexpr uint8_t kCmd0 = 0, kCmd8 = 8, kCmd12 = 12, kCmd16 = 16, kCmd17 = 17, kCmd24 = 24, kCmd25 = 25, kCmd32 = 32,
                  kCmd33 = 33, kCmd38 = 38, kCmd55 = 55, kCmd58 = 58, kCmd59 = 59, kAcmd41 = 41;
constexpr uint8_t kR1Idle = 0x01, kR1IllegalCommand = 0x04;
// Data tokens (spec 7.3.3.2).
constexpr uint8_t kStartBlock = 0xFE, kStartMultiWrite = 0xFC, kStopTran = 0xFD;
constexpr uint8_t kDataAccepted = 0x05;          // data response xxx0 010 1
constexpr uint32_t kInitTimeout_us = 1000000UL;  // ACMD41 (spec 4.2.3: 1 s)
constexpr uint32_t kReadTimeout_us = 100000UL;   // spec 4.6.2.1
constexpr uint32_t kCommandBusy_ms = 300;        // a previous operation still finishing
constexpr uint32_t kEraseTimeout_ms = 10000;
constexpr uint16_t kBusyPollBytes = 16;

inline uint8_t xfer(uint8_t b) { return hal::spi::transfer(b); }
}  // namespace

const char* sd_error_name(SdError e) {
  switch (e) {
    case SdError::kNone: return PSTR("ok");
    case SdError::kNoCard: return PSTR("no-card");
    case SdError::kCmd8: return PSTR("cmd8-voltage");
    case SdError::kInitTimeout: return PSTR("init-timeout");
    case SdError::kOcr: return PSTR("ocr");
    case SdError::kCommand: return PSTR("command-error");
    case SdError::kResponse: return PSTR("no-response");
    case SdError::kReadTimeout: return PSTR("read-timeout");
    case SdError::kReadToken: return PSTR("read-error-token");
    case SdError::kReadCrc: return PSTR("read-crc");
    case SdError::kWriteRejected: return PSTR("write-rejected");
    case SdError::kWriteNoResponse: return PSTR("write-no-response");
    case SdError::kBusyTimeout: return PSTR("busy-timeout");
    case SdError::kNotReady: return PSTR("not-ready");
  }
  return PSTR("?");
}

void SdSpiCard::select() { hal::gpio::write(kSelectPin, false); }

void SdSpiCard::deselect() {
  hal::gpio::write(kSelectPin, true);
  xfer(0xFF);  // eight clocks with CS high: a card releases MISO only after a clock edge
}

SdError SdSpiCard::fail(SdError e) {
  deselect();
  last_error_ = e;
  ++counters_.errors;
  return e;
}

bool SdSpiCard::wait_not_busy(uint32_t timeout_ms) {
  const uint32_t t0 = clock_();
  while (xfer(0xFF) != 0xFF) {
    if ((uint32_t)(clock_() - t0) > timeout_ms * 1000UL) return false;
  }
  return true;
}

uint8_t SdSpiCard::command(uint8_t index, uint32_t arg) {
  if (index != kCmd0 && !wait_not_busy(kCommandBusy_ms)) return 0xFF;
  uint8_t frame[6] = {(uint8_t)(0x40 | index), (uint8_t)(arg >> 24), (uint8_t)(arg >> 16),
                      (uint8_t)(arg >> 8),     (uint8_t)arg,         0};
  frame[5] = crc7(frame, 5);
  hal::spi::transfer(frame, nullptr, 6);
  if (index == kCmd12) xfer(0xFF);  // the stuff byte after CMD12
  uint8_t r1 = 0xFF;
  for (uint8_t i = 0; i < 10 && (r1 & 0x80); ++i) r1 = xfer(0xFF);  // NCR: 0..8 bytes
  return r1;
}

uint8_t SdSpiCard::app_command(uint8_t index, uint32_t arg) {
  command(kCmd55, 0);
  return command(index, arg);
}

SdError SdSpiCard::init(const SdConfig& config, MicrosClock clock) {
  clock_ = clock;
  config_ = config;
  initialised_ = false;
  high_capacity_ = false;
  stream_ = Stream::kIdle;
  hal::spi::init(config.init_clock_hz);
  hal::gpio::set_mode(kSelectPin, hal::gpio::Mode::kOutput);
  hal::gpio::write(kSelectPin, true);
  for (uint8_t i = 0; i < 10; ++i) xfer(0xFF);  // >= 74 clocks with CS high (spec 6.4.1.1)

  select();
  uint8_t r1 = 0xFF;
  for (uint8_t tries = 0; tries < 10 && r1 != kR1Idle; ++tries) r1 = command(kCmd0, 0);
  if (r1 != kR1Idle) return fail(SdError::kNoCard);

  bool v2 = false;
  r1 = command(kCmd8, 0x1AA);  // 2.7-3.6 V, check pattern 0xAA
  if (r1 == kR1Idle) {
    uint8_t r7[4];
    hal::spi::transfer(nullptr, r7, 4);
    if ((r7[2] & 0x0F) != 0x01 || r7[3] != 0xAA) return fail(SdError::kCmd8);
    v2 = true;
  } else if (!(r1 & kR1IllegalCommand)) {
    return fail(r1 == 0xFF ? SdError::kResponse : SdError::kCmd8);
  }

  const uint32_t t0 = clock_();
  for (;;) {
    r1 = app_command(kAcmd41, v2 ? 0x40000000UL : 0);  // HCS: the host takes SDHC/SDXC
    if (r1 == 0) break;
    if (r1 != kR1Idle) return fail(r1 == 0xFF ? SdError::kResponse : SdError::kCommand);
    if ((uint32_t)(clock_() - t0) > kInitTimeout_us) return fail(SdError::kInitTimeout);
  }
  if (v2) {
    if (command(kCmd58, 0) != 0) return fail(SdError::kOcr);
    uint8_t ocr[4];
    hal::spi::transfer(nullptr, ocr, 4);
    high_capacity_ = (ocr[0] & 0x40) != 0;  // CCS
  }
  if (!high_capacity_ && command(kCmd16, kBlockBytes) != 0) return fail(SdError::kCommand);
  if (config.crc && command(kCmd59, 1) != 0) return fail(SdError::kCommand);
  deselect();
  hal::spi::init(config.run_clock_hz);
  initialised_ = true;
  last_error_ = SdError::kNone;
  return SdError::kNone;
}

SdError SdSpiCard::read_block(uint32_t block, uint8_t* data) {
  if (!initialised_ || stream_ != Stream::kIdle) return SdError::kNotReady;
  select();
  uint8_t r1 = command(kCmd17, address(block));
  if (r1 != 0) return fail(r1 == 0xFF ? SdError::kResponse : SdError::kCommand);
  const uint32_t t0 = clock_();
  uint8_t token;
  while ((token = xfer(0xFF)) == 0xFF) {
    if ((uint32_t)(clock_() - t0) > kReadTimeout_us) return fail(SdError::kReadTimeout);
  }
  if (token != kStartBlock) return fail(SdError::kReadToken);
  hal::spi::transfer(nullptr, data, kBlockBytes);
  uint16_t crc = (uint16_t)(xfer(0xFF) << 8);
  crc |= xfer(0xFF);
  if (config_.crc && crc != crc16(data, kBlockBytes)) return fail(SdError::kReadCrc);
  deselect();
  return SdError::kNone;
}

SdError SdSpiCard::write_block(uint32_t block, const uint8_t* data) {
  if (!initialised_ || stream_ != Stream::kIdle) return SdError::kNotReady;
  select();
  uint8_t r1 = command(kCmd24, address(block));
  if (r1 != 0) return fail(r1 == 0xFF ? SdError::kResponse : SdError::kCommand);
  xfer(kStartBlock);
  hal::spi::transfer(data, nullptr, kBlockBytes);
  uint16_t crc = config_.crc ? crc16(data, kBlockBytes) : 0xFFFF;
  xfer((uint8_t)(crc >> 8));
  xfer((uint8_t)crc);
  uint8_t response = xfer(0xFF);
  if ((response & 0x1F) != kDataAccepted) {
    ++counters_.write_rejects;
    return fail(response == 0xFF ? SdError::kWriteNoResponse : SdError::kWriteRejected);
  }
  if (!wait_not_busy(config_.write_timeout_ms)) {
    ++counters_.busy_timeouts;
    return fail(SdError::kBusyTimeout);
  }
  deselect();
  return SdError::kNone;
}

SdError SdSpiCard::erase(uint32_t first, uint32_t last) {
  if (!initialised_ || stream_ != Stream::kIdle) return SdError::kNotReady;
  select();
  if (command(kCmd32, address(first)) != 0 || command(kCmd33, address(last)) != 0 || command(kCmd38, 0) != 0) {
    return fail(SdError::kCommand);
  }
  if (!wait_not_busy(kEraseTimeout_ms)) return fail(SdError::kBusyTimeout);
  deselect();
  return SdError::kNone;
}

SdError SdSpiCard::stream_begin(uint32_t first_block) {
  if (!initialised_ || stream_ != Stream::kIdle) return SdError::kNotReady;
  select();
  uint8_t r1 = command(kCmd25, address(first_block));
  if (r1 != 0) return fail(r1 == 0xFF ? SdError::kResponse : SdError::kCommand);
  stream_ = Stream::kReady;
  stop_requested_ = false;
  return SdError::kNone;
}

SdSpiCard::Step SdSpiCard::stream_fail(SdError e) {
  stream_ = Stream::kIdle;
  fail(e);
  return Step::kError;
}

SdSpiCard::Step SdSpiCard::stream_step(const uint8_t* block, uint16_t data_crc, uint32_t now_us, uint16_t max_bytes) {
  switch (stream_) {
    case Stream::kIdle: return Step::kIdle;
    case Stream::kReady:
      if (stop_requested_) {
        xfer(kStopTran);
        xfer(0xFF);  // Nbr: one byte before the busy starts
        stream_ = Stream::kStopBusy;
        busy_since_us_ = now_us;
        return Step::kBusy;
      }
      if (!block) return Step::kReady;
      xfer(kStartMultiWrite);
      offset_ = 0;
      stream_ = Stream::kSending;
      if (max_bytes) --max_bytes;  // the first slice of data goes in the same call
      // fall through
    case Stream::kSending: {
      uint16_t n = kBlockBytes - offset_;
      if (n > max_bytes) n = max_bytes;
      hal::spi::transfer(block + offset_, nullptr, n);
      offset_ = (uint16_t)(offset_ + n);
      if (offset_ < kBlockBytes) return Step::kSending;
      uint16_t crc = config_.crc ? data_crc : 0xFFFF;
      xfer((uint8_t)(crc >> 8));
      xfer((uint8_t)crc);
      uint8_t response = 0xFF;
      for (uint8_t i = 0; i < 8 && response == 0xFF; ++i) response = xfer(0xFF);
      if (response == 0xFF) return stream_fail(SdError::kWriteNoResponse);
      if ((response & 0x1F) != kDataAccepted) {
        ++counters_.write_rejects;
        return stream_fail(SdError::kWriteRejected);
      }
      stream_ = Stream::kBusy;
      busy_since_us_ = now_us;
      return Step::kAccepted;
    }
    case Stream::kBusy:
    case Stream::kStopBusy: {
      const uint32_t busy_us = now_us - busy_since_us_;
      // A few polls only: a busy card is asked again next iteration, the slice stays for data.
      const uint16_t polls = max_bytes < kBusyPollBytes ? max_bytes : kBusyPollBytes;
      for (uint16_t i = 0; i < polls; ++i) {
        if (xfer(0xFF) != 0xFF) continue;
        if (busy_us > counters_.max_busy_us) counters_.max_busy_us = busy_us;
        if (stream_ == Stream::kStopBusy) {
          stream_ = Stream::kIdle;
          deselect();
          return Step::kStopped;
        }
        stream_ = Stream::kReady;
        return Step::kReady;
      }
      if (busy_us > (uint32_t)config_.write_timeout_ms * 1000UL) {
        ++counters_.busy_timeouts;
        return stream_fail(SdError::kBusyTimeout);
      }
      return Step::kBusy;
    }
  }
  return Step::kError;
}

}  // namespace logger
