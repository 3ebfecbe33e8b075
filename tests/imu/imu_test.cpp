// SPDX-License-Identifier: BSD-3-Clause
// The IMU as the loop uses it: one fetch per 10 ms tick on the simulated clock, with sensors
// vanishing, resetting and the bus sticking. Bus time per fetch is measured on that clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gy80_bus.h"
#include "imu.h"

namespace {
using imu::Error;
constexpr double kG = 9.80665;
constexpr uint8_t kAll = quad::kSensorAccel | quad::kSensorGyro | quad::kSensorMag | quad::kSensorBaro;

// No fetch in any scenario, a re-initialising one included, may take longer than this: well
// inside the sensors task's 3.5 ms budget (firmware/app.cpp), checked after every test on its
// own longest fetch (so it holds whatever order the tests run in).
constexpr uint64_t kWorstFetch_us = 1500;

class ImuTest : public testbus::Gy80Bus {
 protected:
  void SetUp() override {
    testbus::Gy80Bus::SetUp();
    board.accel.set_specific_force_m_s2(0, 0, kG);  // flat, chip z up
    board.mag.set_field_gauss(0.2, 0.0, 0.4);
    board.baro.set_pressure_pa(100000.0);
  }
  void TearDown() override {
    EXPECT_LE(max_us_, kWorstFetch_us) << "longest IMU fetch of this test";
    std::printf("IMU longest fetch in %s: %llu us\n", ::testing::UnitTest::GetInstance()->current_test_info()->name(),
                (unsigned long long)max_us_);
  }
  imu::InitReport init(const imu::Config& config = imu::Config()) {
    imu::InitReport r = imu_.init(config, (uint32_t)testbus::now_us());
    next_tick_us_ = testbus::now_us() + 10000;
    return r;
  }
  // Sleeps to the next 10 ms tick, fetches, returns the fetch's bus time.
  uint64_t tick() {
    uint64_t now = testbus::now_us();
    if (next_tick_us_ > now) advance_us(next_tick_us_ - now);
    next_tick_us_ += 10000;
    uint64_t t0 = testbus::now_us();
    last_t0_ = (uint32_t)t0;
    imu_.fetch((uint32_t)t0);
    uint64_t d = testbus::now_us() - t0;
    max_us_ = std::max(max_us_, d);
    return d;
  }
  // Runs n ticks; returns the longest fetch.
  uint64_t ticks(int n) {
    uint64_t longest = 0;
    for (int i = 0; i < n; ++i) longest = std::max(longest, tick());
    return longest;
  }
  // Ticks until `bit` is healthy again (at most max_ticks); returns the ticks taken or -1.
  int ticks_until_healthy(uint8_t bit, int max_ticks) {
    for (int i = 1; i <= max_ticks; ++i) {
      tick();
      if (imu_.healthy() & bit) return i;
    }
    return -1;
  }

  imu::Imu imu_;
  uint64_t next_tick_us_ = 0;
  uint64_t max_us_ = 0;
  uint32_t last_t0_ = 0;
};

TEST_F(ImuTest, InitBringsUpAllFourAndTheyAreRead) {
  uint64_t t0 = testbus::now_us();
  imu::InitReport r = init();
  std::printf("IMU init (recovery + four chips) at 400 kHz: %llu us\n", (unsigned long long)(testbus::now_us() - t0));
  EXPECT_TRUE(r.all_ok());
  EXPECT_EQ(imu_.healthy(), kAll);
  ticks(10);
  quad::ImuSample s;
  imu_.get(s);
  EXPECT_EQ(s.healthy, kAll);
  EXPECT_EQ(s.t_us, last_t0_);
}

TEST_F(ImuTest, BoardOrientationMapsChipAxesToTheBodyFrame) {
  ASSERT_TRUE(init().all_ok());
  // Default mounting: arrow (chip x) forward, components (chip z) up, so chip y points left.
  board.accel.set_specific_force_m_s2(0.5, 1.0, kG);
  board.gyro.set_rate_rad_s(0.1, 0.2, 0.3);
  board.mag.set_field_gauss(0.2, 0.1, -0.4);
  ticks(10);
  quad::ImuSample s;
  imu_.get(s);
  EXPECT_NEAR(s.accel_m_s2.x, 0.5, 0.04);
  EXPECT_NEAR(s.accel_m_s2.y, -1.0, 0.04);
  EXPECT_NEAR(s.accel_m_s2.z, -kG, 0.04);  // level and still: (0, 0, -g) in the body frame
  EXPECT_NEAR(s.gyro_rad_s.x, 0.1, 0.001);
  EXPECT_NEAR(s.gyro_rad_s.y, -0.2, 0.001);
  EXPECT_NEAR(s.gyro_rad_s.z, -0.3, 0.001);
  EXPECT_NEAR(s.mag_gauss.x, 0.2, 0.002);
  EXPECT_NEAR(s.mag_gauss.y, -0.1, 0.002);
  EXPECT_NEAR(s.mag_gauss.z, 0.4, 0.002);
}

TEST_F(ImuTest, ScheduleAndBusTimePerFetch) {
  ASSERT_TRUE(init().all_ok());
  int accel = 0, gyro = 0, mag = 0, baro = 0;
  uint64_t sum = 0, longest = 0, longest_mag = 0, longest_baro = 0;
  const int n = 300;
  for (int i = 0; i < n; ++i) {
    uint64_t d = tick();
    sum += d;
    longest = std::max(longest, d);
    uint8_t f = imu_.fresh();
    accel += (f & quad::kSensorAccel) != 0;
    gyro += (f & quad::kSensorGyro) != 0;
    mag += (f & quad::kSensorMag) != 0;
    baro += (f & quad::kSensorBaro) != 0;
    if (i % 2 == 0) longest_mag = std::max(longest_mag, d);
    if (i % 2 == 1) longest_baro = std::max(longest_baro, d);
    EXPECT_EQ(imu_.healthy(), kAll);
  }
  std::printf("IMU fetch at 400 kHz: mean %.0f us, max %llu us (compass loops %llu, baro loops %llu)\n",
              (double)sum / n, (unsigned long long)longest, (unsigned long long)longest_mag,
              (unsigned long long)longest_baro);
  std::printf("IMU fresh in %d fetches: accel %d, gyro %d, mag %d, baro %d\n", n, accel, gyro, mag, baro);
  EXPECT_EQ(accel, n);
  EXPECT_EQ(gyro, n);          // 200 Hz output data rate: always something new at 100 Hz
  EXPECT_EQ(mag, n / 2 - 1);   // the first compass fetch precedes its first measurement (27 ms)
  EXPECT_GE(baro, n / 4 - 3);  // oss 3 on the odd loops: one pressure every 40 ms
  EXPECT_LE(longest, 750u);
  const imu::Health& h = imu_.health(imu::kAccel);
  EXPECT_EQ(h.failures, 0);
  EXPECT_EQ(board.baro.early_result_reads(), 0u);
}

TEST_F(ImuTest, ReadsStartedBeforeTheTickLeaveTheFetchOnlyTheBarometer) {
  // On the AVR the queued bursts go on the bus 1 ms before the tick (hal::i2c::start_before_tick)
  // and run in the TWI interrupt; here start_queued() runs them at that moment.
  ASSERT_TRUE(init().all_ok());
  ticks(4);  // the compass's first measurement is in
  uint64_t with_prefetch = 0, without = 0;
  int fresh_ok = 0;
  const int n = 100;
  for (int i = 0; i < n; ++i) {
    advance_us(next_tick_us_ - testbus::now_us() - 1000);
    hal::i2c::start_queued();
    with_prefetch = std::max(with_prefetch, tick());
    const uint8_t f = imu_.fresh();
    fresh_ok += (f & quad::kSensorAccel) && (f & quad::kSensorGyro);
    EXPECT_EQ(imu_.healthy(), kAll);
  }
  for (int i = 0; i < n; ++i) without = std::max(without, tick());
  std::printf("IMU fetch with the bursts read before the tick: max %llu us (polled: %llu us)\n",
              (unsigned long long)with_prefetch, (unsigned long long)without);
  EXPECT_EQ(fresh_ok, n);
  // Without a compass burst or a barometer conversion, the polled fetch moves 20-30 bytes
  // (450-700 us); with the bursts done only the barometer's few bytes are left.
  EXPECT_LT(with_prefetch, 250u);
  EXPECT_GT(without, 450u);
  EXPECT_EQ(imu_.health(imu::kGyro).failures, 0);
  // The prefetched samples are what the chips hold: the same checks as a polled read.
  board.gyro.set_rate_rad_s(0.1, 0.2, 0.3);
  advance_us(next_tick_us_ - testbus::now_us() - 1000);
  hal::i2c::start_queued();  // this burst may predate the new rate; the next one has it
  tick();
  tick();
  quad::ImuSample s;
  imu_.get(s);
  EXPECT_NEAR(s.gyro_rad_s.x, 0.1, 0.001);
}

TEST_F(ImuTest, WithoutACompassTheBarometerRunsEveryLoop) {
  imu::Config c;
  c.enabled = quad::kSensorAccel | quad::kSensorGyro | quad::kSensorBaro;
  imu::InitReport r = init(c);
  EXPECT_TRUE(r.all_ok());  // a disabled sensor reports no error
  EXPECT_EQ(imu_.healthy(), c.enabled);
  int baro = 0;
  for (int i = 0; i < 300; ++i) {
    tick();
    baro += (imu_.fresh() & quad::kSensorBaro) != 0;
  }
  // oss 3: a pressure every third loop (30 ms), one loop in 26 for the temperature.
  EXPECT_GE(baro, 92);
  EXPECT_LE(baro, 100);
  EXPECT_EQ(board.mag.transactions(), 0u);
}

TEST_F(ImuTest, WrongChipAtStartIsReportedAndTheRestRuns) {
  board.gyro.set_device_id(0xD4);  // an L3GD20 where the L3G4200D should be
  imu::InitReport r = init();
  EXPECT_EQ(r.error[imu::kGyro], Error::kWrongChipId);
  EXPECT_EQ(r.error[imu::kAccel], Error::kNone);
  EXPECT_EQ(r.error[imu::kMag], Error::kNone);
  EXPECT_EQ(r.error[imu::kBaro], Error::kNone);
  EXPECT_FALSE(r.all_ok());
  EXPECT_EQ(imu_.healthy(), kAll & ~quad::kSensorGyro);
  ticks(100);  // re-probed every 0.5 s, refused every time, the rest unaffected
  EXPECT_EQ(imu_.healthy(), kAll & ~quad::kSensorGyro);
  EXPECT_EQ(imu_.health(imu::kGyro).last_error, Error::kWrongChipId);
  EXPECT_EQ(imu_.health(imu::kAccel).failures, 0);
}

TEST_F(ImuTest, AccelerometerPulledOffMidFlightAndPluggedBackIn) {
  ASSERT_TRUE(init().all_ok());
  ticks(10);
  detach(devices::Adxl345Model::kAddress);
  uint64_t longest = 0;
  for (int i = 0; i < 3; ++i) {
    longest = std::max(longest, tick());
    EXPECT_TRUE(imu_.fresh() & quad::kSensorGyro);  // the gyro never misses a beat
    EXPECT_FALSE(imu_.fresh() & quad::kSensorAccel);
  }
  EXPECT_FALSE(imu_.healthy() & quad::kSensorAccel);  // three NACKs in a row
  EXPECT_EQ(imu_.health(imu::kAccel).nacks, 3);
  EXPECT_EQ(imu_.recoveries(), 1);          // (the one in init is not counted)
  longest = std::max(longest, ticks(200));  // re-probed (and NACKed) every 0.5 s
  EXPECT_FALSE(imu_.healthy() & quad::kSensorAccel);
  std::printf("IMU fetch with the accelerometer gone: max %llu us\n", (unsigned long long)longest);
  EXPECT_LE(longest, 750u);

  attach(devices::Adxl345Model::kAddress);
  int t = ticks_until_healthy(quad::kSensorAccel, 60);
  ASSERT_GT(t, 0);
  EXPECT_LE(t, 51);  // within one re-probe interval
  EXPECT_EQ(imu_.health(imu::kAccel).reinits, 1);
  ticks(2);
  EXPECT_TRUE(imu_.fresh() & quad::kSensorAccel);
  quad::ImuSample s;
  imu_.get(s);
  EXPECT_NEAR(s.accel_m_s2.z, -kG, 0.04);
}

TEST_F(ImuTest, BrownedOutChipsAreReinitialisedAtOnce) {
  ASSERT_TRUE(init().all_ok());
  ticks(10);
  board.accel.power_cycle();  // standby, DATA_FORMAT 0: the read-back sees it
  uint64_t d = tick();
  // Unhealthy and re-initialised in the same fetch: a reset chip needs no waiting.
  EXPECT_TRUE(imu_.healthy() & quad::kSensorAccel);
  EXPECT_EQ(imu_.health(imu::kAccel).reinits, 1);
  EXPECT_EQ(imu_.health(imu::kAccel).last_error, Error::kNone);
  EXPECT_EQ(imu_.health(imu::kAccel).failures, 1);
  EXPECT_TRUE(board.accel.measuring());
  std::printf("IMU fetch that re-initialises the ADXL345: %llu us\n", (unsigned long long)d);

  board.gyro.power_cycle();  // power-down: it simply stops producing data
  int t = 0;
  while (imu_.health(imu::kGyro).reinits == 0 && t < 30) {
    tick();
    ++t;
  }
  EXPECT_EQ(t, 10);  // the stale limit
  EXPECT_TRUE(imu_.healthy() & quad::kSensorGyro);
  EXPECT_TRUE(board.gyro.powered());
  tick();
  EXPECT_TRUE(imu_.fresh() & quad::kSensorGyro);

  board.mag.power_cycle();
  ticks(4);
  EXPECT_TRUE(imu_.healthy() & quad::kSensorMag);
  EXPECT_EQ(imu_.health(imu::kMag).reinits, 1);
  EXPECT_EQ(board.mag.reg(2), 0x00);
}

TEST_F(ImuTest, StuckBusCostsOneDeadlinePerFetchAndRecovers) {
  ASSERT_TRUE(init().all_ok());
  ticks(10);
  hal::fake::i2c_set_bus_stuck(true);  // a slave holds SCL low; recovery will free it
  uint64_t longest = 0;
  for (int i = 0; i < 3; ++i) longest = std::max(longest, tick());
  std::printf("IMU fetch with the bus stuck: max %llu us\n", (unsigned long long)longest);
  // One 7-byte read deadline (438 us) plus the recovery's 9 clocks and STOP at 100 kHz.
  EXPECT_LE(longest, 600u);
  // Every sensor due in a faulted fetch counts the fault; compass and barometer are due in
  // alternate fetches, so they follow a little later.
  EXPECT_EQ(imu_.healthy() & (quad::kSensorAccel | quad::kSensorGyro), 0);
  EXPECT_EQ(imu_.recoveries(), 1);
  EXPECT_EQ(imu_.health(imu::kAccel).timeouts, 3);
  EXPECT_EQ(imu_.health(imu::kGyro).timeouts, 0);  // never tried after the accel timed out
  int t = 0;
  while (imu_.healthy() != kAll && t < 100) {
    tick();
    ++t;
  }
  EXPECT_EQ(imu_.healthy(), kAll);
  EXPECT_LE(t, 55);  // 0.5 s re-probe interval, then one sensor per fetch
}

TEST_F(ImuTest, ShortedBusNeverStallsTheLoop) {
  ASSERT_TRUE(init().all_ok());
  ticks(10);
  hal::fake::i2c_set_bus_stuck(true, true);  // recovery cannot free it
  uint64_t longest = ticks(500);             // five seconds
  std::printf("IMU fetch with the bus shorted: max %llu us, %u recoveries in 5 s\n", (unsigned long long)longest,
              imu_.recoveries());
  EXPECT_LE(longest, 600u);
  EXPECT_EQ(imu_.healthy(), 0);
  EXPECT_LE(imu_.recoveries(), 52);  // rate-limited: at most one per 100 ms
  hal::fake::i2c_set_bus_stuck(false);
  int t = 0;
  while (imu_.healthy() != kAll && t < 100) {
    tick();
    ++t;
  }
  EXPECT_EQ(imu_.healthy(), kAll);
}

TEST_F(ImuTest, BarometerComesBackAndPressureFlowsAgain) {
  ASSERT_TRUE(init().all_ok());
  ticks(20);
  detach(devices::Bmp085Model::kAddress);
  ticks(30);
  EXPECT_FALSE(imu_.healthy() & quad::kSensorBaro);
  EXPECT_TRUE(imu_.healthy() & quad::kSensorAccel);
  attach(devices::Bmp085Model::kAddress);
  board.baro.set_pressure_pa(98765.0);
  ASSERT_GT(ticks_until_healthy(quad::kSensorBaro, 60), 0);
  quad::BaroSample b;
  int got = 0;
  for (int i = 0; i < 20; ++i) {
    tick();
    if (imu_.get_baro(b)) ++got;
  }
  EXPECT_GT(got, 2);
  EXPECT_NEAR(b.pressure_pa, 98765.0, 4.0);
  EXPECT_EQ(board.baro.early_result_reads(), 0u);
}

// Re-initialising a sensor adds its init to a normal fetch; the BMP085's (ID + 22 calibration
// bytes) is the biggest read, the compass's (ID, three writes, 9-byte read-back) the slowest
// in all.
TEST_F(ImuTest, FetchThatReinitialisesTheBarometerStaysBounded) {
  ASSERT_TRUE(init().all_ok());
  ticks(10);
  detach(devices::Bmp085Model::kAddress);
  ticks(10);
  attach(devices::Bmp085Model::kAddress);
  uint64_t longest = ticks(60);
  EXPECT_TRUE(imu_.healthy() & quad::kSensorBaro);
  std::printf("IMU fetch re-initialising the BMP085: max %llu us\n", (unsigned long long)longest);
  EXPECT_LE(longest, 1500u);
}

}  // namespace
