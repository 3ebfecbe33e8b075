// SPDX-License-Identifier: BSD-3-Clause
// imu.h - the GY-80 (Geeetech 10DOF) sensor set of the paper: ADXL345 accelerometer (0x53),
// L3G4200D gyroscope (0x69), HMC5883L compass (0x1E) and BMP085 barometer (0x77) on one I2C
// bus, driven register by register from their datasheets (adxl345.h, l3g4200d.h, hmc5883l.h,
// bmp085.h), with the board orientation in one place (orientation.h).
//
// Zephyr-style split: fetch() does the bus I/O of one loop iteration; get() converts what was
// fetched to SI units in the body frame and touches no bus. The accelerometer, gyro and compass
// bursts of the next fetch are queued at the end of each one (hal::i2c::queue_read), so the TWI
// interrupt can read them while the CPU does something else; fetch() then finishes them (or, if
// nothing started them, runs them) and judges the bytes exactly as a polled read.
//
// Failures: every transfer has a deadline sized to its bytes (sensor_bus.h). A failed fetch keeps
// the previous value (the fresh() bit stays clear); `failures_to_unhealthy` consecutive failures
// mark the sensor unhealthy, and bus recovery (9 SCL pulses + STOP) is tried, at most once per
// `recovery_interval_us`. A chip found reset (config read-back differs, gyro stopped converting)
// is unhealthy at once. Unhealthy sensors are not read; one of them at a time is re-probed
// (chip ID, then the full init) every `reprobe_interval_us`, so a sensor that comes back is
// picked up again. After a timeout (stuck bus) no further transfer is tried in that fetch, so one
// fetch costs at most one deadline. Worst case per fetch at 400 kHz (simulated bus, imu_test
// prints it): about 0.7 ms normally, about 1.4 ms in the fetch that re-initialises a sensor.
//
// Pure apart from the bus: time comes in as now_us.
#pragma once

#include <stdint.h>

#include "adxl345.h"
#include "bmp085.h"
#include "hmc5883l.h"
#include "l3g4200d.h"
#include "orientation.h"
#include "quad_types.h"
#include "sensor_bus.h"

namespace imu {

enum SensorIndex : uint8_t { kAccel = 0, kGyro = 1, kMag = 2, kBaro = 3, kSensorCount = 4 };

struct Config {
  Orientation orientation = kGy80ArrowForwardComponentsUp;
  Adxl345::Config accel;
  L3g4200d::Config gyro;
  Hmc5883l::Config mag;
  Bmp085::Config baro;
  uint32_t bus_clock_hz = 400000;
  // The compass is read every mag_every-th fetch (2: 50 Hz at a 100 Hz loop, under the chip's
  // 75 Hz); barometer steps run in the other fetches, so no iteration carries both.
  uint8_t mag_every = 2;
  uint8_t failures_to_unhealthy = 3;
  uint32_t reprobe_interval_us = 500000;
  uint32_t recovery_interval_us = 100000;
  uint8_t enabled = quad::kSensorAccel | quad::kSensorGyro | quad::kSensorMag | quad::kSensorBaro;
};

struct InitReport {
  Error error[kSensorCount];
  bool all_ok() const {
    return error[0] == Error::kNone && error[1] == Error::kNone && error[2] == Error::kNone && error[3] == Error::kNone;
  }
};

class Imu {
 public:
  // Starts the TWI at config.bus_clock_hz (hal::i2c::init), clocks the bus free once (a slave
  // may still hold SDA from before a reset), then initialises every enabled sensor. Sensors that
  // fail are unhealthy and re-probed by fetch(); the report says why each failed.
  InitReport init(const Config& config, uint32_t now_us);

  // The bus I/O of one loop iteration (see the header comment for the schedule and bounds).
  void fetch(uint32_t now_us);

  // Accelerometer, gyro and compass in SI units, body frame: the last good values, the healthy
  // mask, and now_us of the last fetch. No bus I/O.
  void get(quad::ImuSample& out) const;
  // The newest barometer reading; true when it is new since the previous call.
  bool get_baro(quad::BaroSample& out);

  uint8_t fresh() const { return fresh_; }      // SensorBit: updated by the last fetch
  uint8_t healthy() const { return healthy_; }  // SensorBit
  const Health& health(SensorIndex s) const;
  uint16_t recoveries() const { return recoveries_; }
  const Config& config() const { return config_; }

  Adxl345& accel() { return accel_; }
  L3g4200d& gyro() { return gyro_; }
  Hmc5883l& mag() { return mag_; }
  Bmp085& baro() { return baro_; }

 private:
  Link& link(uint8_t s);
  Error init_sensor(uint8_t s);
  Error fetch_sensor(uint8_t s, uint32_t now_us, bool& produced);
  hal::i2c::Status finish_queued(uint8_t s);
  void discard_queued();
  void queue_next();
  void record_ok(uint8_t s);
  void record_failure(uint8_t s, Error e, uint32_t now_us);
  void reprobe(uint32_t now_us);
  static bool bus_fault(hal::i2c::Status status);

  Config config_;
  Adxl345 accel_;
  L3g4200d gyro_;
  Hmc5883l mag_;
  Bmp085 baro_;
  uint32_t next_probe_us_[kSensorCount] = {0, 0, 0, 0};
  uint32_t last_recovery_us_ = 0;
  uint32_t t_us_ = 0;
  uint16_t recoveries_ = 0;
  uint8_t ever_initialized_ = 0;  // SensorBit
  uint8_t healthy_ = 0;
  uint8_t fresh_ = 0;
  uint8_t turn_ = 0;
  uint8_t probe_next_ = 0;    // round-robin start for re-probes
  bool bus_faulted_ = false;  // a timeout in this fetch: no more transfers
  bool recovery_wanted_ = false;
  bool recovered_once_ = false;
  // The next fetch's accelerometer, gyro and compass bursts, queued at the end of this one so
  // the TWI interrupt can read them before it (hal::i2c::start_before_tick).
  static constexpr uint8_t kQueuedSensors = 3;  // kAccel, kGyro, kMag
  static constexpr uint8_t kBurstBytes = 7;
  static_assert(Adxl345::kFetchBytes == kBurstBytes && L3g4200d::kFetchBytes == kBurstBytes &&
                    Hmc5883l::kFetchBytes == kBurstBytes,
                "one burst buffer size for the three queued reads");
  hal::i2c::ReadJob jobs_[kQueuedSensors] = {};
  uint8_t bursts_[kQueuedSensors][kBurstBytes] = {};
  uint8_t queued_ = 0;  // SensorBit
};

}  // namespace imu
