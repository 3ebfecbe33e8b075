// SPDX-License-Identifier: BSD-3-Clause
// The harness's TWI and SPI units on a bare simulated ATmega2560 (flash full of NOPs, so every
// instruction is one cycle): a transfer driven through the registers as the firmware's driver
// does it takes exactly the time computed from TWBR/TWPS and SPR/SPI2X.
#include <gtest/gtest.h>

#include <sim_avr.h>

#include <cstring>
#include <vector>

#include "i2c_device.h"
#include "spi_unit.h"
#include "twi_unit.h"

namespace {

constexpr uint16_t kTwbr = 0xB8, kTwsr = 0xB9, kTwdr = 0xBB, kTwcr = 0xBC;
constexpr uint8_t kTwint = 0x80, kTwea = 0x40, kTwsta = 0x20, kTwsto = 0x10, kTwwc = 0x08, kTwen = 0x04;
constexpr uint16_t kSpcr = 0x4C, kSpsr = 0x4D, kSpdr = 0x4E, kDdrb = 0x24, kPortb = 0x25;

struct BareChip {
  avr_t* avr;
  BareChip() {
    avr = avr_make_mcu_by_name("atmega2560");
    avr_init(avr);
    avr->log = LOG_NONE;
    avr->frequency = 16000000;
    std::memset(avr->flash, 0, avr->flashend + 1);  // NOP everywhere
  }
  ~BareChip() {
    avr_terminate(avr);
    free(avr);
  }
  void write(uint16_t a, uint8_t v) {
    auto& io = avr->io[AVR_DATA_TO_IO(a)];
    if (io.w.c) {
      io.w.c(avr, a, v, io.w.param);
    } else {
      avr->data[a] = v;
    }
  }
  uint8_t read(uint16_t a) {
    auto& io = avr->io[AVR_DATA_TO_IO(a)];
    return io.r.c ? io.r.c(avr, a, io.r.param) : avr->data[a];
  }
  // Runs until (reg & mask) == want; returns the cycles it took (capped).
  uint64_t until(uint16_t reg, uint8_t mask, uint8_t want) {
    const uint64_t start = avr->cycle;
    while ((avr->data[reg] & mask) != want && avr->cycle - start < 1000000) avr_run(avr);
    return avr->cycle - start;
  }
};

class Slave : public hal::fake::I2cDevice {
 public:
  bool on_start(bool read) override {
    starts.push_back(read);
    return true;
  }
  bool on_write(uint8_t b) override {
    written.push_back(b);
    return true;
  }
  uint8_t on_read(bool) override { return next++; }
  void on_stop() override { ++stops; }
  std::vector<bool> starts;
  std::vector<uint8_t> written;
  uint8_t next = 0x10;
  int stops = 0;
};

struct TwiFixture : ::testing::Test {
  BareChip chip;
  Slave slave;
  avrsim::TwiUnit twi{chip.avr, [this](uint8_t a) { return a == 0x53 ? &slave : nullptr; }};
  uint64_t command(uint8_t twcr) {
    chip.write(kTwcr, twcr);
    return chip.until(kTwcr, kTwint, kTwint);
  }
  uint8_t status() { return chip.avr->data[kTwsr] & 0xF8; }
};

TEST_F(TwiFixture, ReadRegistersTakesTheBusTimeOfTwbrAndTwps) {
  for (int twps : {0, 1}) {
    for (int twbr : {12, 72}) {  // 400 kHz and 100 kHz at prescaler 1
      chip.write(kTwsr, (uint8_t)twps);
      chip.write(kTwbr, (uint8_t)twbr);
      chip.write(kTwcr, kTwen);
      const uint64_t scl = 16 + 2 * twbr * (twps ? 4 : 1);
      ASSERT_EQ(twi.scl_period_cycles(), scl);
      slave = Slave();
      const uint64_t t0 = chip.avr->cycle;
      uint64_t start = command(kTwint | kTwsta | kTwen);
      EXPECT_EQ(status(), 0x08);
      chip.write(kTwdr, 0x53 << 1);
      uint64_t sla_w = command(kTwint | kTwen);
      EXPECT_EQ(status(), 0x18);  // the datasheet's code (simavr 1.6 said 0x28)
      chip.write(kTwdr, 0x32);
      uint64_t data = command(kTwint | kTwen);
      EXPECT_EQ(status(), 0x28);
      uint64_t rstart = command(kTwint | kTwsta | kTwen);
      EXPECT_EQ(status(), 0x10);
      chip.write(kTwdr, (0x53 << 1) | 1);
      command(kTwint | kTwen);
      EXPECT_EQ(status(), 0x40);
      uint8_t got[6];
      for (int i = 0; i < 6; ++i) {
        command((uint8_t)(kTwint | kTwen | (i < 5 ? kTwea : 0)));
        EXPECT_EQ(status(), i < 5 ? 0x50 : 0x58);
        got[i] = chip.read(kTwdr);
      }
      chip.write(kTwcr, kTwint | kTwen | kTwsto);
      uint64_t stop = chip.until(kTwcr, kTwsto, 0);
      const uint64_t total = chip.avr->cycle - t0;
      // Each wait is exact to the cycle (1-cycle NOPs); the register writes cost no cycles here.
      EXPECT_NEAR((double)start, (double)scl, 2);
      EXPECT_NEAR((double)sla_w, (double)(9 * scl), 2);
      EXPECT_NEAR((double)data, (double)(9 * scl), 2);
      EXPECT_NEAR((double)rstart, (double)(3 * scl / 2), 2);
      EXPECT_NEAR((double)stop, (double)scl, 2);
      const uint64_t expected = scl + 9 * scl * 2 + 3 * scl / 2 + 9 * scl * 7 + scl;
      EXPECT_NEAR((double)total, (double)expected, 24) << "twbr " << twbr << " twps " << twps;
      if (twbr == 12 && twps == 0) {
        EXPECT_EQ(9 * scl, 360u);  // 22.5 us a byte at 400 kHz
      }
      for (int i = 0; i < 6; ++i) EXPECT_EQ(got[i], 0x10 + i);
      EXPECT_EQ(slave.written, std::vector<uint8_t>({0x32}));
      EXPECT_EQ(slave.starts, std::vector<bool>({false, true}));
      EXPECT_EQ(slave.stops, 1);
      EXPECT_EQ(chip.avr->data[kTwcr] & kTwint, 0);  // no TWINT after a STOP
    }
  }
}

TEST_F(TwiFixture, AbsentAddressIsNackedAndTwdrWriteWhileBusyCollides) {
  chip.write(kTwbr, 12);
  chip.write(kTwcr, kTwen);
  command(kTwint | kTwsta | kTwen);
  chip.write(kTwdr, 0x1E << 1);
  chip.write(kTwcr, kTwint | kTwen);
  chip.write(kTwdr, 0x55);  // TWINT low: a collision, the byte is not taken
  EXPECT_TRUE(chip.avr->data[kTwcr] & kTwwc);
  chip.until(kTwcr, kTwint, kTwint);
  EXPECT_EQ(status(), 0x20);
  EXPECT_EQ(chip.avr->data[kTwdr], 0x1E << 1);
  // TWEN off releases the bus at once.
  chip.write(kTwcr, 0);
  EXPECT_FALSE(twi.busy());
  EXPECT_EQ(status(), 0xF8);
}

class Echo {  // any object of the SD card's shape
 public:
  uint8_t exchange(uint8_t b) {
    bytes.push_back(b);
    return (uint8_t)(b + 1);
  }
  void select(bool s) { selects.push_back(s); }
  void set_time_us(uint64_t t) { time_us = t; }
  std::vector<uint8_t> bytes;
  std::vector<bool> selects;
  uint64_t time_us = 0;
};

TEST(SpiUnit, ByteTimeFollowsSprAndSpi2xAndTheSlaveAnswers) {
  BareChip chip;
  avrsim::SpiUnit spi(chip.avr, 'B', 0);
  Echo echo;
  avrsim::SpiSlaveRef<Echo> ref(echo);
  spi.attach(&ref);
  chip.write(kPortb, 0x01);  // as hal/avr/spi_avr.cpp: SS high, then outputs
  chip.write(kDdrb, 0x07);
  chip.write(kPortb, 0x00);  // chip select low: selected
  ASSERT_EQ(echo.selects, std::vector<bool>({true}));
  struct Case {
    uint8_t spr, spi2x;
    uint64_t cycles;
  };
  for (const Case& c : {Case{0, 1, 16}, Case{0, 0, 32}, Case{1, 0, 128}, Case{3, 0, 1024}, Case{3, 1, 512}}) {
    chip.write(kSpcr, (uint8_t)(0x40 | 0x10 | c.spr));  // SPE, MSTR
    chip.write(kSpsr, c.spi2x);
    ASSERT_EQ(spi.byte_cycles(), c.cycles);
    chip.write(kSpdr, 0x41);
    chip.write(kSpdr, 0x99);  // during the transfer: WCOL, ignored
    const uint64_t took = chip.until(kSpsr, 0x80, 0x80);
    EXPECT_NEAR((double)took, (double)c.cycles, 2) << "spr " << (int)c.spr << " spi2x " << (int)c.spi2x;
    EXPECT_TRUE(chip.read(kSpsr) & 0x40);
    EXPECT_EQ(chip.read(kSpdr), 0x42);
    EXPECT_EQ(chip.avr->data[kSpsr] & 0xC0, 0);  // SPSR read then SPDR access cleared SPIF, WCOL
  }
  EXPECT_EQ(echo.bytes, std::vector<uint8_t>(5, 0x41));
  spi.set_fault(avrsim::SpiUnit::Fault::kStalled);
  chip.write(kSpdr, 0x41);
  chip.until(kSpsr, 0x80, 0x80);
  EXPECT_EQ(chip.read(kSpdr), 0x00);  // busy card holds MISO low
  spi.set_fault(avrsim::SpiUnit::Fault::kPulled);
  chip.read(kSpsr);
  chip.write(kSpdr, 0x41);
  chip.until(kSpsr, 0x80, 0x80);
  EXPECT_EQ(chip.read(kSpdr), 0xFF);  // nothing on MISO
  chip.write(kPortb, 0x01);
  EXPECT_EQ(echo.selects, std::vector<bool>({true}));  // pulled: the card sees nothing
  EXPECT_EQ(spi.stats().bytes, 7u);
  EXPECT_EQ(spi.stats().collisions, 5u);
}

}  // namespace
