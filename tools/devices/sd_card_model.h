// SPDX-License-Identifier: BSD-3-Clause
// sd_card_model.h - an SD card at the bus level, SPI mode (SD Physical Layer Simplified
// Specification chapter 7), backed by an image file: for the host tests (hal::fake::spi_attach)
// and the simulator (simavr's SPI unit and the SS pin).
//
// What the bus sees: commands of 6 bytes (CRC7 checked for CMD0 and CMD8, and for all once
// CMD59 turned CRC mode on), R1 after one NCR byte, R3 (CMD58) and R7 (CMD8), CMD55/ACMD41
// initialisation that stays idle for a configurable time, SDSC byte or SDHC block addressing,
// CMD17 reads (start token, data, CRC16), CMD24 and CMD25 writes (start tokens 0xFE / 0xFC, stop
// tran 0xFD, data response, busy as 0x00 bytes for a configurable time), CMD32/33/38 erase,
// CMD13 status. Unknown commands answer "illegal command".
//
// Faults: stalls (the next writes stay busy for a given time), removal (MISO floats high, all
// state lost), power cut. A block reaches the image (memory and file) only when its busy period
// ends: after a power cut or a removal the image holds exactly the blocks the card committed.
//
// The image file is what a user takes off the card afterwards: a block the host could not write
// there (disk full, I/O error) is data lost, so the card keeps the first such failure in
// image_error() and the tool that owns the card reports it and fails (quad-sitl exits 1).
//
// The model reads no clock: its owner moves time with set_time_us() (the host SPI fake does
// before every byte; the simulator from its cycle counter).
#pragma once

#include <stdint.h>

#include <cstdio>
#include <deque>
#include <string>
#include <vector>

#include "fake_hal.h"

namespace devices {

class SdCard : public hal::fake::SpiDevice {
 public:
  static constexpr uint32_t kBlockBytes = 512;

  struct Config {
    bool high_capacity = true;      // SDHC (block addresses); false: SDSC v2 (byte addresses)
    bool version1 = false;          // an SD 1.x card: CMD8 is illegal (implies SDSC)
    uint32_t init_busy_us = 50000;  // ACMD41 answers idle for this long after the first one
    uint32_t write_busy_us = 300;   // programming time of one block
    uint32_t erase_busy_us = 2000;
    uint8_t erased_byte = 0x00;  // DATA_STAT_AFTER_ERASE
  };

  // Opens (and keeps open) an existing image file, a multiple of 512 bytes; throws
  // std::runtime_error when it cannot.
  explicit SdCard(const std::string& image_path);
  SdCard(const std::string& image_path, const Config& config);
  ~SdCard() override;
  SdCard(const SdCard&) = delete;
  SdCard& operator=(const SdCard&) = delete;

  // ---- the bus (hal::fake::SpiDevice) ----
  uint8_t exchange(uint8_t mosi) override;
  void select(bool selected) override;
  void set_time_us(uint64_t t_us) override;

  // ---- faults ----
  // The next `blocks` written blocks each stay busy for busy_us (instead of write_busy_us).
  void stall_next_writes(uint32_t busy_us, uint32_t blocks = 1);
  // Every write from now on is answered "write error" (a worn-out or locked card).
  void set_write_errors(bool on) { write_errors_ = on; }
  // Never leaves the idle state (ACMD41 keeps answering idle): a broken card.
  void set_never_ready(bool on) { never_ready_ = on; }
  void remove();  // pulled: floats high, loses the block in programming, needs init when back
  void insert();
  void power_cut();  // loses the block in programming and every state; needs init afterwards
  bool present() const { return present_; }

  // ---- what happened, for tests ----
  uint64_t time_us() const { return time_us_; }
  uint32_t blocks_committed() const { return blocks_committed_; }
  uint32_t blocks_read() const { return blocks_read_; }
  uint32_t commands(uint8_t index) const { return index < 64 ? command_counts_[index] : 0; }
  uint32_t crc_errors() const { return crc_errors_; }
  bool crc_mode() const { return crc_on_; }
  bool initialised() const { return spi_mode_ && !idle_; }
  uint32_t block_count() const { return (uint32_t)(image_.size() / kBlockBytes); }
  const uint8_t* block(uint32_t index) const { return image_.data() + (size_t)index * kBlockBytes; }
  // Index of the last block committed by a write (UINT32_MAX before any).
  uint32_t last_committed_block() const { return last_committed_; }
  // Empty while every committed block reached the image file; else why the first one did not
  // ("cannot write block 100 of card.img: File too large"). The card itself goes on (the block
  // is in image_ and readable): the loss is the host's, and its owner reports it.
  const std::string& image_error() const { return image_error_; }

 private:
  enum class Rx : uint8_t { kCommand, kWriteToken, kWriteData };
  void handle_command();
  void r1(uint8_t value);
  uint8_t r1_status() const { return idle_ ? 0x01 : 0x00; }
  bool address_to_block(uint32_t arg, uint32_t& block) const;
  void finish_busy();
  void commit(uint32_t block, const uint8_t* data);
  void close_image();
  void lose_state();

  Config config_;
  std::vector<uint8_t> image_;
  std::string image_path_;
  std::FILE* file_ = nullptr;
  std::string image_error_;
  uint64_t time_us_ = 0;
  bool present_ = true;
  bool selected_ = false;
  bool spi_mode_ = false;  // CMD0 seen since power-up
  bool idle_ = true;
  bool app_next_ = false;
  bool crc_on_ = false;
  bool acmd41_started_ = false;
  uint64_t acmd41_first_us_ = 0;
  bool write_errors_ = false;
  bool never_ready_ = false;

  uint8_t cmd_[6] = {};
  uint8_t cmd_len_ = 0;
  std::deque<uint8_t> out_;
  Rx rx_ = Rx::kCommand;
  bool multi_ = false;
  uint32_t write_block_ = 0;
  std::vector<uint8_t> data_;
  bool busy_ = false;
  uint64_t busy_until_us_ = 0;
  bool pending_ = false;  // a block waiting for its busy to end
  uint32_t pending_block_ = 0;
  std::vector<uint8_t> pending_data_;
  bool stop_after_busy_ = false;
  uint32_t erase_first_ = 0, erase_last_ = 0;
  std::deque<uint32_t> stalls_us_;

  uint32_t blocks_committed_ = 0;
  uint32_t blocks_read_ = 0;
  uint32_t crc_errors_ = 0;
  uint32_t last_committed_ = 0xFFFFFFFFu;
  uint32_t command_counts_[64] = {};
};

}  // namespace devices
