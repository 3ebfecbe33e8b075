// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fake_hal.h"
#include "hal/clock.h"
#include "hal/i2c.h"
#include "twi_master.h"

namespace {
using hal::i2c::Status;

// A register-file slave: the first byte written sets the register pointer, later bytes write
// registers with auto-increment, reads auto-increment too.
class RegisterDevice : public hal::fake::I2cDevice {
 public:
  uint8_t regs[256] = {};
  uint8_t pointer = 0;
  bool first_write = false;
  int nack_after_bytes = -1;  // NACK the n-th data byte of a write
  int written = 0;
  int starts = 0, stops = 0;

  bool on_start(bool read) override {
    ++starts;
    if (!read) {
      first_write = true;
      written = 0;
    }
    return true;
  }
  bool on_write(uint8_t byte) override {
    if (nack_after_bytes >= 0 && written++ >= nack_after_bytes) return false;
    if (first_write) {
      pointer = byte;
      first_write = false;
    } else {
      regs[pointer++] = byte;
    }
    return true;
  }
  uint8_t on_read(bool) override { return regs[pointer++]; }
  void on_stop() override { ++stops; }
};

class I2cTest : public ::testing::Test {
 protected:
  void SetUp() override {
    hal::fake::reset();
    hal::clock::init();
    hal::i2c::init(400000);
    for (int i = 0; i < 256; ++i) dev_.regs[i] = (uint8_t)(i ^ 0x5A);
    hal::fake::i2c_attach(0x53, &dev_);
  }
  RegisterDevice dev_;
};

TEST(TwiBitRate, FourHundredKilohertzAtSixteenMegahertz) {
  EXPECT_EQ(hal::twi::bit_rate_register(16000000UL, 400000), 12);  // 16e6 / (16 + 24) = 400 kHz
  EXPECT_EQ(hal::twi::bit_rate_register(16000000UL, 100000), 72);
  EXPECT_EQ(hal::twi::bit_rate_register(16000000UL, 2000000), 0);  // clamped, not wrapped
  EXPECT_EQ(hal::twi::bit_rate_register(16000000UL, 10000), 255);
}

TEST_F(I2cTest, RegisterReadUsesRepeatedStartAndAutoIncrement) {
  uint8_t buf[6] = {};
  ASSERT_EQ(hal::i2c::read_registers(0x53, 0x32, buf, 6), Status::kOk);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(buf[i], (0x32 + i) ^ 0x5A);
  EXPECT_EQ(dev_.starts, 2);  // START + repeated START
  EXPECT_EQ(dev_.stops, 1);
}

TEST_F(I2cTest, RegisterWriteLandsInTheDevice) {
  ASSERT_EQ(hal::i2c::write_register(0x53, 0x2D, 0x08), Status::kOk);
  EXPECT_EQ(dev_.regs[0x2D], 0x08);
}

TEST_F(I2cTest, TransfersTakeRealisticBusTime) {
  uint32_t t0 = hal::clock::now_us();
  uint8_t buf[6];
  ASSERT_EQ(hal::i2c::read_registers(0x53, 0x32, buf, 6), Status::kOk);
  uint32_t us = hal::clock::now_us() - t0;
  // 2 address bytes + 1 register + 6 data = 9 bytes of 22.5 us each, plus START/STOP bits.
  EXPECT_GE(us, 200u);
  EXPECT_LE(us, 260u);
}

TEST_F(I2cTest, MissingDeviceIsAnAddressNack) {
  uint8_t buf[1];
  EXPECT_EQ(hal::i2c::read_registers(0x69, 0x0F, buf, 1), Status::kAddressNack);
  EXPECT_EQ(hal::i2c::stats().address_nacks, 1);
  // The bus was released with a STOP and still works.
  EXPECT_EQ(hal::i2c::read_registers(0x53, 0x00, buf, 1), Status::kOk);
}

TEST_F(I2cTest, RefusedDataByteIsADataNack) {
  dev_.nack_after_bytes = 1;  // accepts the register pointer, refuses the value
  EXPECT_EQ(hal::i2c::write_register(0x53, 0x2D, 0x08), Status::kDataNack);
  EXPECT_EQ(hal::i2c::stats().data_nacks, 1);
  EXPECT_EQ(dev_.stops, 1);
}

TEST_F(I2cTest, StuckBusTimesOutAtTheDeadlineInsteadOfHanging) {
  hal::fake::i2c_set_bus_stuck(true);
  uint32_t t0 = hal::clock::now_us();
  uint8_t buf[6];
  EXPECT_EQ(hal::i2c::read_registers(0x53, 0x32, buf, 6, 1500), Status::kTimeout);
  uint32_t waited = hal::clock::now_us() - t0;
  EXPECT_GE(waited, 1500u);
  EXPECT_LE(waited, 1500u + 250u);  // the deadline, plus the bounded STOP wait at most
  EXPECT_EQ(hal::i2c::stats().timeouts, 1);
}

TEST_F(I2cTest, DefaultTimeoutBoundsEveryCall) {
  hal::fake::i2c_set_bus_stuck(true);
  uint32_t t0 = hal::clock::now_us();
  EXPECT_EQ(hal::i2c::write_register(0x53, 0x2D, 0x08), Status::kTimeout);
  EXPECT_LE(hal::clock::now_us() - t0, (uint32_t)hal::i2c::kDefaultTimeoutUs + 250u);
}

TEST_F(I2cTest, RecoveryClocksNinePulsesThenStopAndFreesTheBus) {
  hal::fake::i2c_set_bus_stuck(true);
  uint8_t buf[1];
  ASSERT_EQ(hal::i2c::read_registers(0x53, 0x00, buf, 1), Status::kTimeout);
  int stops_before = dev_.stops;
  hal::i2c::recover_bus();
  // Nine low/high SCL pulses, then STOP: SCL low, SDA low, SCL high, SDA high.
  std::string expected;
  for (int i = 0; i < 9; ++i) expected += "cC";
  expected += "cdCD";
  EXPECT_EQ(hal::fake::i2c_recovery_trace(), expected);
  EXPECT_EQ(dev_.stops, stops_before + 1);  // the slave saw the STOP
  EXPECT_EQ(hal::i2c::stats().recoveries, 1);
  EXPECT_EQ(hal::i2c::read_registers(0x53, 0x00, buf, 1), Status::kOk);
}

TEST_F(I2cTest, PermanentFaultStillTimesOutAfterRecovery) {
  hal::fake::i2c_set_bus_stuck(true, true);
  hal::i2c::recover_bus();
  uint8_t buf[1];
  EXPECT_EQ(hal::i2c::read_registers(0x53, 0x00, buf, 1), Status::kTimeout);
}

TEST_F(I2cTest, DeviceVanishingBetweenTransfersIsNackedNotCrashed) {
  uint8_t buf[2];
  ASSERT_EQ(hal::i2c::read_registers(0x53, 0x00, buf, 2), Status::kOk);
  hal::fake::i2c_detach(0x53);
  EXPECT_EQ(hal::i2c::read_registers(0x53, 0x00, buf, 2), Status::kAddressNack);
  hal::fake::i2c_attach(0x53, &dev_);
  EXPECT_EQ(hal::i2c::read_registers(0x53, 0x00, buf, 2), Status::kOk);
}

// A device that detaches itself halfway through a burst read, like a loose connector.
class VanishingDevice : public RegisterDevice {
 public:
  int reads = 0;
  uint8_t on_read(bool ack) override {
    if (++reads == 3) hal::fake::i2c_detach(0x1E);
    return RegisterDevice::on_read(ack);
  }
};

TEST_F(I2cTest, DeviceVanishingMidTransferReadsFloatingBusHigh) {
  VanishingDevice v;
  v.regs[3] = 0x11;
  v.regs[4] = 0x22;
  v.regs[5] = 0x33;
  hal::fake::i2c_attach(0x1E, &v);
  uint8_t buf[6] = {};
  EXPECT_EQ(hal::i2c::read_registers(0x1E, 0x03, buf, 6), Status::kOk);
  EXPECT_EQ(buf[2], 0x33);
  EXPECT_EQ(buf[3], 0xFF);  // nobody drives SDA any more
  EXPECT_EQ(buf[5], 0xFF);
}

TEST_F(I2cTest, BadArgumentsAreRefusedWithoutTouchingTheBus) {
  uint8_t buf[1];
  EXPECT_EQ(hal::i2c::read_registers(0x53, 0x00, buf, 0), Status::kBadArgument);
  EXPECT_EQ(hal::i2c::read(0x80, buf, 1), Status::kBadArgument);
  EXPECT_EQ(hal::i2c::write(0x53, nullptr, 1), Status::kBadArgument);
  EXPECT_EQ(dev_.starts, 0);
}

TEST(I2cStatusName, EveryStatusHasAName) {
  EXPECT_STREQ(hal::i2c::status_name(Status::kTimeout), "timeout");
  EXPECT_STREQ(hal::i2c::status_name(Status::kAddressNack), "address-nack");
  EXPECT_STREQ(hal::i2c::status_name(Status::kOk), "ok");
}

}  // namespace

// ---- queued reads (twi_async.h: the TWI interrupt's state machine) ---------------------------

namespace {
using hal::i2c::ReadJob;

TEST_F(I2cTest, QueuedReadsChainWithRepeatedStartsAndEndWithOneStop) {
  RegisterDevice second;
  for (int i = 0; i < 256; ++i) second.regs[i] = (uint8_t)(255 - i);
  hal::fake::i2c_attach(0x69, &second);
  ReadJob a = {}, b = {};
  uint8_t abuf[7] = {}, bbuf[3] = {};
  ASSERT_TRUE(hal::i2c::queue_read(a, 0x53, 0x31, abuf, 7));
  ASSERT_TRUE(hal::i2c::queue_read(b, 0x69, 0x28, bbuf, 3));
  EXPECT_EQ(dev_.starts, 0);  // nothing on the bus before start_queued() or finish()
  hal::i2c::start_queued();
  EXPECT_EQ(hal::i2c::finish(a), Status::kOk);
  EXPECT_EQ(hal::i2c::finish(b), Status::kOk);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(abuf[i], (0x31 + i) ^ 0x5A);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(bbuf[i], 255 - (0x28 + i));
  EXPECT_EQ(dev_.stops + second.stops, 1);  // one STOP for the whole queue
  EXPECT_EQ(hal::i2c::stats().transfers, 2);
}

TEST_F(I2cTest, AQueuedReadTakesTheTimeOfItsBytes) {
  ReadJob a = {};
  uint8_t buf[6];
  ASSERT_TRUE(hal::i2c::queue_read(a, 0x53, 0x32, buf, 6));
  const uint32_t t0 = hal::clock::now_us();
  ASSERT_EQ(hal::i2c::finish(a), Status::kOk);  // started here: nothing else started it
  const uint32_t us = hal::clock::now_us() - t0;
  EXPECT_GE(us, 200u);  // 9 bytes of 22.5 us and the STARTs, as the polled read
  EXPECT_LE(us, 260u);
}

TEST_F(I2cTest, AQueuedReadOfAMissingDeviceIsANackAndTheNextStillRuns) {
  ReadJob a = {}, b = {};
  uint8_t abuf[2], bbuf[2];
  ASSERT_TRUE(hal::i2c::queue_read(a, 0x1E, 0x03, abuf, 2));  // nobody at 0x1E
  ASSERT_TRUE(hal::i2c::queue_read(b, 0x53, 0x00, bbuf, 2));
  EXPECT_EQ(hal::i2c::finish(a), Status::kAddressNack);
  EXPECT_EQ(hal::i2c::finish(b), Status::kOk);
  EXPECT_EQ(bbuf[1], 0x01 ^ 0x5A);
  EXPECT_EQ(hal::i2c::stats().address_nacks, 1);
  EXPECT_EQ(hal::i2c::stats().transfers, 2);
}

TEST_F(I2cTest, AStuckBusEndsTheQueueAtTheFirstDeadlineAndTheRestIsNotSent) {
  hal::fake::i2c_set_bus_stuck(true);
  ReadJob a = {}, b = {};
  uint8_t abuf[6], bbuf[6];
  ASSERT_TRUE(hal::i2c::queue_read(a, 0x53, 0x32, abuf, 6, 400));
  ASSERT_TRUE(hal::i2c::queue_read(b, 0x53, 0x32, bbuf, 6, 400));
  const uint32_t t0 = hal::clock::now_us();
  EXPECT_EQ(hal::i2c::finish(a), Status::kTimeout);
  const uint32_t waited = hal::clock::now_us() - t0;
  EXPECT_GE(waited, 400u);
  EXPECT_LE(waited, 420u);
  EXPECT_EQ(hal::i2c::finish(b), Status::kTimeout);  // unsent: returns at once, counts nothing
  EXPECT_EQ(hal::clock::now_us() - t0, waited);
  EXPECT_EQ(hal::i2c::stats().timeouts, 1);
  EXPECT_EQ(hal::i2c::stats().transfers, 1);
  // The unit was reset: after the bus comes free, reads work again.
  hal::fake::i2c_set_bus_stuck(false);
  EXPECT_EQ(hal::i2c::read_registers(0x53, 0x00, abuf, 1), Status::kOk);
}

TEST_F(I2cTest, ABlockingCallWaitsForTheQueueFirst) {
  ReadJob a = {};
  uint8_t abuf[7], buf[1];
  ASSERT_TRUE(hal::i2c::queue_read(a, 0x53, 0x31, abuf, 7));
  EXPECT_EQ(hal::i2c::write_register(0x53, 0x2D, 0x08), Status::kOk);
  EXPECT_EQ(hal::i2c::finish(a), Status::kOk);  // read before the write went out
  EXPECT_EQ(abuf[0], 0x31 ^ 0x5A);
  EXPECT_EQ(dev_.regs[0x2D], 0x08);
  EXPECT_EQ(hal::i2c::read_registers(0x53, 0x2D, buf, 1), Status::kOk);
  EXPECT_EQ(buf[0], 0x08);
}

TEST_F(I2cTest, TheQueueRefusesBadArgumentsAndAFifthJob) {
  ReadJob jobs[hal::i2c::kReadQueueSlots + 1] = {};
  uint8_t buf[1];
  EXPECT_FALSE(hal::i2c::queue_read(jobs[0], 0x80, 0x00, buf, 1));  // address above 0x7F
  EXPECT_FALSE(hal::i2c::queue_read(jobs[0], 0x53, 0x00, buf, 0));  // nothing to read
  EXPECT_FALSE(hal::i2c::queue_read(jobs[0], 0x53, 0x00, nullptr, 1));
  EXPECT_EQ(hal::i2c::finish(jobs[0]), Status::kBadArgument);  // never queued
  for (uint8_t i = 0; i < hal::i2c::kReadQueueSlots; ++i) {
    EXPECT_TRUE(hal::i2c::queue_read(jobs[i], 0x53, i, buf, 1));
  }
  EXPECT_FALSE(hal::i2c::queue_read(jobs[hal::i2c::kReadQueueSlots], 0x53, 0, buf, 1));
  EXPECT_FALSE(hal::i2c::queue_read(jobs[0], 0x53, 0, buf, 1));  // already queued
  for (uint8_t i = 0; i < hal::i2c::kReadQueueSlots; ++i) EXPECT_EQ(hal::i2c::finish(jobs[i]), Status::kOk);
}
}  // namespace
