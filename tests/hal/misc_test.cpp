// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <string.h>

#include "fake_hal.h"
#include "hal/eeprom.h"
#include "hal/gpio.h"
#include "hal/spi.h"
#include "hal/system.h"

namespace {

class MiscTest : public ::testing::Test {
 protected:
  void SetUp() override { hal::fake::reset(); }
};

TEST_F(MiscTest, EepromStartsErasedAndRoundTrips) {
  uint8_t b[4];
  ASSERT_TRUE(hal::eeprom::read(0, b, 4));
  EXPECT_EQ(b[0], 0xFF);
  const uint8_t data[4] = {1, 2, 3, 4};
  ASSERT_TRUE(hal::eeprom::update(100, data, 4));
  ASSERT_TRUE(hal::eeprom::read(100, b, 4));
  EXPECT_EQ(0, memcmp(b, data, 4));
}

TEST_F(MiscTest, EepromUpdateWritesOnlyChangedCells) {
  const uint8_t a[4] = {1, 2, 3, 4};
  const uint8_t c[4] = {1, 2, 9, 4};
  hal::eeprom::update(0, a, 4);
  uint32_t after_first = hal::fake::eeprom_byte_writes();
  hal::eeprom::update(0, c, 4);
  EXPECT_EQ(hal::fake::eeprom_byte_writes() - after_first, 1u);
}

TEST_F(MiscTest, EepromWriteKeepsTheCellBusyForItsWriteTimeAsTheChipDoes) {
  EXPECT_TRUE(hal::eeprom::ready());
  const uint8_t a[2] = {7, 8};
  uint64_t t0 = hal::fake::clock_total_ticks();
  hal::eeprom::update(10, a, 1);
  EXPECT_EQ(hal::fake::clock_total_ticks(), t0);  // the first byte starts at once
  EXPECT_FALSE(hal::eeprom::ready());
  hal::fake::clock_advance_us(hal::eeprom::kWriteTime_us - 1);
  EXPECT_FALSE(hal::eeprom::ready());
  hal::fake::clock_advance_us(1);
  EXPECT_TRUE(hal::eeprom::ready());
  // Two changed bytes: the second waits for the first, as eeprom_update_block() does.
  t0 = hal::fake::clock_total_ticks();
  const uint8_t b[2] = {1, 2};
  hal::eeprom::update(20, b, 2);
  EXPECT_EQ(hal::fake::clock_total_ticks() - t0, 2u * hal::eeprom::kWriteTime_us);
  // Unchanged bytes cost nothing.
  hal::fake::clock_advance_us(hal::eeprom::kWriteTime_us);
  t0 = hal::fake::clock_total_ticks();
  hal::eeprom::update(20, b, 2);
  EXPECT_EQ(hal::fake::clock_total_ticks(), t0);
  EXPECT_TRUE(hal::eeprom::ready());
}

TEST_F(MiscTest, EepromCellsAreReachableForCorruptionAndSurviveAWarmReset) {
  const uint8_t a[1] = {0x42};
  hal::eeprom::update(5, a, 1);
  EXPECT_EQ(hal::fake::eeprom_cells()[5], 0x42);
  hal::fake::eeprom_cells()[5] ^= 0x01;
  uint8_t r = 0;
  hal::eeprom::read(5, &r, 1);
  EXPECT_EQ(r, 0x43);
  hal::fake::warm_reset(0);
  hal::eeprom::read(5, &r, 1);
  EXPECT_EQ(r, 0x43);
  hal::fake::reset();
  hal::eeprom::read(5, &r, 1);
  EXPECT_EQ(r, 0xFF);
}

TEST_F(MiscTest, EepromRejectsOutOfRange) {
  uint8_t b[8];
  EXPECT_FALSE(hal::eeprom::read(4090, b, 8));
  EXPECT_TRUE(hal::eeprom::read(4088, b, 8));
  EXPECT_FALSE(hal::eeprom::update(0xFFFF, b, 2));
  EXPECT_FALSE(hal::eeprom::read(0, b, 5000));
}

TEST_F(MiscTest, ResetCauseNamesTheMostSeriousCause) {
  EXPECT_STREQ(hal::system::reset_cause_name(hal::system::kResetPowerOn), "power-on");
  EXPECT_STREQ(hal::system::reset_cause_name(hal::system::kResetWatchdog | hal::system::kResetExternal), "watchdog");
  EXPECT_STREQ(hal::system::reset_cause_name(hal::system::kResetBrownOut), "brown-out");
  EXPECT_STREQ(hal::system::reset_cause_name(0), "none");
  hal::fake::set_reset_cause(hal::system::kResetWatchdog);
  EXPECT_EQ(hal::system::reset_cause(), hal::system::kResetWatchdog);
}

TEST_F(MiscTest, WatchdogStateIsObservable) {
  EXPECT_FALSE(hal::fake::watchdog_enabled());
  hal::system::watchdog_enable(hal::system::WatchdogTimeout::k250ms);
  hal::system::watchdog_kick();
  EXPECT_TRUE(hal::fake::watchdog_enabled());
  EXPECT_EQ(hal::fake::watchdog_kicks(), 1u);
}

TEST_F(MiscTest, GpioOutputsAndInputs) {
  const hal::gpio::Pin led = {hal::gpio::Port::B, 7};
  hal::gpio::set_mode(led, hal::gpio::Mode::kOutput);
  hal::gpio::write(led, true);
  EXPECT_TRUE(hal::gpio::read(led));
  hal::gpio::toggle(led);
  EXPECT_FALSE(hal::gpio::read(led));
  const hal::gpio::Pin in = {hal::gpio::Port::K, 3};
  hal::gpio::set_mode(in, hal::gpio::Mode::kInputPullup);
  hal::fake::gpio_set_input((uint8_t)hal::gpio::Port::K, 0x08);
  EXPECT_TRUE(hal::gpio::read(in));
  EXPECT_EQ(hal::fake::gpio_port_direction((uint8_t)hal::gpio::Port::B), 0x80);
}

class Echo : public hal::fake::SpiDevice {
 public:
  uint8_t exchange(uint8_t mosi) override { return (uint8_t)(mosi + 1); }
};

TEST_F(MiscTest, SpiClockRoundsDownAndExchangesFullDuplex) {
  hal::spi::init(5000000);
  EXPECT_EQ(hal::spi::clock_hz(), 4000000u);
  hal::spi::init(100000);
  EXPECT_EQ(hal::spi::clock_hz(), 125000u);   // slowest divider, 128
  EXPECT_EQ(hal::spi::transfer(0x10), 0xFF);  // nothing attached: MISO floats high
  Echo e;
  hal::fake::spi_attach(&e);
  uint8_t out[3] = {1, 2, 3}, in[3] = {};
  hal::spi::transfer(out, in, 3);
  EXPECT_EQ(in[2], 4);
}

}  // namespace
