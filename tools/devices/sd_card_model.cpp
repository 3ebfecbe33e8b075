// SPDX-License-Identifier: BSD-3-Clause
#include "sd_card_model.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace devices {
namespace {
// Bitwise, independently of libs/logger's table-driven code, so the tests cross-check both.
uint8_t crc7_bits(const uint8_t* data, size_t length) {
  uint8_t crc = 0;
  for (size_t i = 0; i < length; ++i) {
    for (int bit = 7; bit >= 0; --bit) {
      bool in = ((data[i] >> bit) & 1) != ((crc >> 6) & 1);
      crc = (uint8_t)((crc << 1) & 0x7F);
      if (in) crc ^= 0x09;
    }
  }
  return crc;
}
uint16_t crc16_bits(const uint8_t* data, size_t length) {
  uint16_t crc = 0;
  for (size_t i = 0; i < length; ++i) {
    crc ^= (uint16_t)(data[i] << 8);
    for (int b = 0; b < 8; ++b) crc = (uint16_t)((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
  }
  return crc;
}
constexpr uint8_t kIllegal = 0x04, kCrcError = 0x08, kAddressError = 0x20, kParameterError = 0x40;
}  // namespace

SdCard::SdCard(const std::string& image_path) : SdCard(image_path, Config()) {}

SdCard::SdCard(const std::string& image_path, const Config& config) : config_(config), image_path_(image_path) {
  if (config_.version1) config_.high_capacity = false;
  file_ = std::fopen(image_path.c_str(), "r+b");
  if (!file_) throw std::runtime_error("sd card model: cannot open " + image_path);
  // Unbuffered: commit() writes each block through at once, and a failed write leaves nothing
  // behind in a buffer to land later at another offset.
  if (std::setvbuf(file_, nullptr, _IONBF, 0) != 0) {
    close_image();
    throw std::runtime_error("sd card model: cannot open " + image_path + " unbuffered");
  }
  const long size = std::fseek(file_, 0, SEEK_END) == 0 ? std::ftell(file_) : -1;
  if (size <= 0 || size % kBlockBytes) {
    close_image();
    throw std::runtime_error("sd card model: " + image_path + " is not a whole number of 512-byte blocks");
  }
  image_.resize((size_t)size);
  if (std::fseek(file_, 0, SEEK_SET) != 0 || std::fread(image_.data(), 1, image_.size(), file_) != image_.size()) {
    close_image();
    throw std::runtime_error("sd card model: cannot read " + image_path);
  }
}

SdCard::~SdCard() { close_image(); }

void SdCard::close_image() {
  // Every block went through (and was checked) in commit(): a close that fails loses nothing
  // more, but says so if nothing else did.
  if (file_ && std::fclose(file_) != 0 && image_error_.empty()) image_error_ = "cannot close " + image_path_;
  file_ = nullptr;
}

void SdCard::commit(uint32_t block, const uint8_t* data) {
  std::memcpy(image_.data() + (size_t)block * kBlockBytes, data, kBlockBytes);
  // Written through block by block: a run that ends any way (a crash of the tool too) leaves the
  // image holding every block the card committed.
  errno = 0;
  const bool written = std::fseek(file_, (long)block * (long)kBlockBytes, SEEK_SET) == 0 &&
                       std::fwrite(data, 1, kBlockBytes, file_) == kBlockBytes && std::fflush(file_) == 0;
  if (!written && image_error_.empty()) {
    image_error_ = "cannot write block " + std::to_string(block) + " of " + image_path_ + ": " +
                   (errno ? std::strerror(errno) : "write failed");
  }
  if (!written) std::clearerr(file_);
}

void SdCard::lose_state() {
  spi_mode_ = false;
  idle_ = true;
  app_next_ = false;
  crc_on_ = false;
  acmd41_started_ = false;
  cmd_len_ = 0;
  out_.clear();
  rx_ = Rx::kCommand;
  busy_ = false;
  pending_ = false;  // the block being programmed never makes it
  stop_after_busy_ = false;
}

void SdCard::remove() {
  present_ = false;
  lose_state();
}
void SdCard::insert() { present_ = true; }
void SdCard::power_cut() { lose_state(); }

void SdCard::stall_next_writes(uint32_t busy_us, uint32_t blocks) {
  for (uint32_t i = 0; i < blocks; ++i) stalls_us_.push_back(busy_us);
}

void SdCard::set_time_us(uint64_t t_us) {
  if (t_us > time_us_) time_us_ = t_us;
  if (busy_ && time_us_ >= busy_until_us_) finish_busy();
}

void SdCard::finish_busy() {
  busy_ = false;
  if (pending_) {
    commit(pending_block_, pending_data_.data());
    pending_ = false;
    ++blocks_committed_;
    last_committed_ = pending_block_;
  }
  if (stop_after_busy_) {
    stop_after_busy_ = false;
    rx_ = Rx::kCommand;
  }
}

void SdCard::select(bool selected) {
  selected_ = selected;
  cmd_len_ = 0;
  if (!selected && rx_ == Rx::kWriteData) rx_ = Rx::kCommand;  // a block broken off is discarded
}

void SdCard::r1(uint8_t value) {
  out_.push_back(0xFF);  // NCR: one byte
  out_.push_back(value);
}

bool SdCard::address_to_block(uint32_t arg, uint32_t& block) const {
  if (config_.high_capacity) {
    block = arg;
  } else {
    if (arg % kBlockBytes) return false;
    block = arg / kBlockBytes;
  }
  return block < block_count();
}

uint8_t SdCard::exchange(uint8_t mosi) {
  if (!present_) return 0xFF;
  if (busy_ && time_us_ >= busy_until_us_) finish_busy();
  if (!selected_) return 0xFF;
  uint8_t miso = 0xFF;
  if (!out_.empty()) {
    miso = out_.front();
    out_.pop_front();
  } else if (busy_) {
    miso = 0x00;
  }

  switch (rx_) {
    case Rx::kCommand:
      if (busy_ || !out_.empty()) break;
      if (cmd_len_ == 0 && (mosi & 0xC0) != 0x40) break;
      cmd_[cmd_len_++] = mosi;
      if (cmd_len_ == 6) {
        cmd_len_ = 0;
        handle_command();
      }
      break;
    case Rx::kWriteToken:
      if (busy_ || !out_.empty()) break;
      // The data start token: 0xFE for CMD24's single block, 0xFC for each block of CMD25.
      if ((mosi == 0xFE && !multi_) || (mosi == 0xFC && multi_)) {
        rx_ = Rx::kWriteData;
        data_.clear();
      } else if (mosi == 0xFD && multi_) {
        busy_ = true;  // the stop tran token: a short busy, then commands again
        busy_until_us_ = time_us_ + 50;
        stop_after_busy_ = true;
        out_.push_back(0xFF);  // Nbr
      } else if ((mosi & 0xC0) == 0x40 && !multi_) {
        rx_ = Rx::kCommand;  // the host gave up on the single block
        cmd_[0] = mosi;
        cmd_len_ = 1;
      }
      break;
    case Rx::kWriteData: {
      data_.push_back(mosi);
      if (data_.size() < kBlockBytes + 2) break;
      uint16_t crc = (uint16_t)((data_[kBlockBytes] << 8) | data_[kBlockBytes + 1]);
      rx_ = multi_ ? Rx::kWriteToken : Rx::kCommand;
      if (crc_on_ && crc != crc16_bits(data_.data(), kBlockBytes)) {
        ++crc_errors_;
        out_.push_back(0x0B);  // data rejected: CRC error
        if (!multi_) rx_ = Rx::kCommand;
        break;
      }
      if (write_errors_ || write_block_ >= block_count()) {
        out_.push_back(0x0D);  // data rejected: write error
        break;
      }
      out_.push_back(0x05);  // accepted
      uint32_t busy_us = config_.write_busy_us;
      if (!stalls_us_.empty()) {
        busy_us = stalls_us_.front();
        stalls_us_.pop_front();
      }
      busy_ = true;
      busy_until_us_ = time_us_ + busy_us;
      pending_ = true;
      pending_block_ = write_block_++;
      pending_data_.assign(data_.begin(), data_.begin() + kBlockBytes);
      break;
    }
  }
  return miso;
}

void SdCard::handle_command() {
  const uint8_t index = cmd_[0] & 0x3F;
  const uint32_t arg = ((uint32_t)cmd_[1] << 24) | ((uint32_t)cmd_[2] << 16) | ((uint32_t)cmd_[3] << 8) | cmd_[4];
  const bool crc_ok = (cmd_[5] >> 1) == crc7_bits(cmd_, 5) && (cmd_[5] & 1);
  ++command_counts_[index];
  const bool app = app_next_;
  app_next_ = false;

  if (index == 0) {
    if (!crc_ok) return;  // not yet in SPI mode: a bad CRC gets no answer at all
    spi_mode_ = true;
    idle_ = true;
    crc_on_ = false;
    acmd41_started_ = false;
    r1(0x01);
    return;
  }
  if (!spi_mode_) return;  // SD bus mode: nothing on MISO
  if ((crc_on_ || index == 8) && !crc_ok) {
    ++crc_errors_;
    r1((uint8_t)(r1_status() | kCrcError));
    return;
  }
  if (app) {
    if (index == 41) {
      if (!acmd41_started_) {
        acmd41_started_ = true;
        acmd41_first_us_ = time_us_;
      }
      const bool hcs = arg & 0x40000000UL;
      const bool ready =
          !never_ready_ && time_us_ - acmd41_first_us_ >= config_.init_busy_us && (hcs || !config_.high_capacity);
      if (ready) idle_ = false;
      r1(r1_status());
      return;
    }
    r1((uint8_t)(r1_status() | kIllegal));
    return;
  }
  uint32_t block = 0;
  switch (index) {
    case 8:
      if (config_.version1) {
        r1((uint8_t)(r1_status() | kIllegal));
        return;
      }
      r1(r1_status());
      out_.push_back(0x00);
      out_.push_back(0x00);
      out_.push_back((uint8_t)((arg >> 8) & 0x0F) == 0x01 ? 0x01 : 0x00);  // 2.7-3.6 V accepted
      out_.push_back((uint8_t)arg);                                        // check pattern echoed
      return;
    case 55:
      app_next_ = true;
      r1(r1_status());
      return;
    case 58: {
      uint32_t ocr = 0x00FF8000UL;  // 2.7-3.6 V
      if (!idle_) ocr |= 0x80000000UL | (config_.high_capacity ? 0x40000000UL : 0);
      r1(r1_status());
      for (int s = 24; s >= 0; s -= 8) out_.push_back((uint8_t)(ocr >> s));
      return;
    }
    case 59:
      crc_on_ = arg & 1;
      r1(r1_status());
      return;
    default: break;
  }
  if (idle_) {  // everything else needs the card out of the idle state
    r1((uint8_t)(0x01 | kIllegal));
    return;
  }
  switch (index) {
    case 12:
      out_.push_back(0xFF);  // stuff byte
      r1(0x00);
      return;
    case 13:
      r1(0x00);
      out_.push_back(0x00);
      return;
    case 16: r1(arg == kBlockBytes || config_.high_capacity ? 0x00 : kParameterError); return;
    case 17: {
      if (!address_to_block(arg, block)) {
        r1(kAddressError);
        return;
      }
      r1(0x00);
      out_.push_back(0xFF);  // NAC
      out_.push_back(0xFE);
      const uint8_t* d = image_.data() + (size_t)block * kBlockBytes;
      out_.insert(out_.end(), d, d + kBlockBytes);
      uint16_t crc = crc16_bits(d, kBlockBytes);
      out_.push_back((uint8_t)(crc >> 8));
      out_.push_back((uint8_t)crc);
      ++blocks_read_;
      return;
    }
    case 24:
    case 25:
      if (!address_to_block(arg, block)) {
        r1(kAddressError);
        return;
      }
      r1(0x00);
      multi_ = index == 25;
      write_block_ = block;
      rx_ = Rx::kWriteToken;
      return;
    case 32:
    case 33:
      if (!address_to_block(arg, block)) {
        r1(kAddressError);
        return;
      }
      (index == 32 ? erase_first_ : erase_last_) = block;
      r1(0x00);
      return;
    case 38: {
      r1(0x00);
      std::vector<uint8_t> erased(kBlockBytes, config_.erased_byte);
      for (uint32_t b = erase_first_; b <= erase_last_ && b < block_count(); ++b) commit(b, erased.data());
      busy_ = true;
      busy_until_us_ = time_us_ + config_.erase_busy_us;
      return;
    }
    default: r1(kIllegal); return;
  }
}

}  // namespace devices
