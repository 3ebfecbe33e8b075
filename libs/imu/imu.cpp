// SPDX-License-Identifier: BSD-3-Clause
#include "imu.h"

#include "hal/clock.h"
#include "hal/i2c.h"

namespace imu {

Link& Imu::link(uint8_t s) {
  switch (s) {
    case kAccel: return accel_.link();
    case kGyro: return gyro_.link();
    case kMag: return mag_.link();
    default: return baro_.link();
  }
}

const Health& Imu::health(SensorIndex s) const {
  switch (s) {
    case kAccel: return accel_.link().health();
    case kGyro: return gyro_.link().health();
    case kMag: return mag_.link().health();
    default: return baro_.link().health();
  }
}

bool Imu::bus_fault(hal::i2c::Status status) {
  return status == hal::i2c::Status::kTimeout || status == hal::i2c::Status::kBusError ||
         status == hal::i2c::Status::kArbitrationLost;
}

Error Imu::init_sensor(uint8_t s) {
  switch (s) {
    case kAccel: return accel_.init(config_.accel);
    case kGyro: return gyro_.init(config_.gyro);
    case kMag: return mag_.init(config_.mag);
    default: return baro_.init(config_.baro);
  }
}

InitReport Imu::init(const Config& config, uint32_t now_us) {
  config_ = config;
  if (!valid(config_.orientation)) config_.orientation = kGy80ArrowForwardComponentsUp;
  if (config_.mag_every == 0) config_.mag_every = 1;
  if (config_.failures_to_unhealthy == 0) config_.failures_to_unhealthy = 1;
  discard_queued();  // the HAL must not keep pointers into a fetch that is being started over
  hal::i2c::init(config_.bus_clock_hz);
  hal::i2c::recover_bus();

  InitReport report;
  healthy_ = 0;
  fresh_ = 0;
  ever_initialized_ = 0;
  turn_ = 0;
  t_us_ = now_us;
  bus_faulted_ = false;
  recovery_wanted_ = false;
  for (uint8_t s = 0; s < kSensorCount; ++s) {
    Link& l = link(s);
    l.set_bus_clock_hz(config_.bus_clock_hz);
    l.health() = Health();
    report.error[s] = Error::kNone;
    if (!(config_.enabled & (1u << s))) continue;
    Error e = init_sensor(s);
    report.error[s] = e;
    if (e == Error::kNone) {
      healthy_ |= (uint8_t)(1u << s);
      ever_initialized_ |= (uint8_t)(1u << s);
    } else {
      l.health().last_error = e;
      next_probe_us_[s] = now_us + config_.reprobe_interval_us;
    }
    l.health().healthy = e == Error::kNone;
  }
  return report;
}

hal::i2c::Status Imu::finish_queued(uint8_t s) {
  queued_ &= (uint8_t) ~(1u << s);
  return link(s).finish(jobs_[s]);
}

void Imu::discard_queued() {
  for (uint8_t s = 0; s < kQueuedSensors; ++s) {
    if (queued_ & (1u << s)) Link::discard(jobs_[s]);
  }
  queued_ = 0;
}

void Imu::queue_next() {
  const bool mag_turn = turn_ == 0;  // turn_ already counts the next fetch
  for (uint8_t s = 0; s < kQueuedSensors; ++s) {
    const uint8_t bit = (uint8_t)(1u << s);
    if (!(config_.enabled & bit) || !(healthy_ & bit) || (s == kMag && !mag_turn)) continue;
    const uint8_t reg = s == kAccel  ? Adxl345::kFetchRegister
                        : s == kGyro ? L3g4200d::kFetchRegister
                                     : Hmc5883l::kFetchRegister;
    if (link(s).queue(jobs_[s], reg, bursts_[s], kBurstBytes)) queued_ |= bit;
  }
}

Error Imu::fetch_sensor(uint8_t s, uint32_t now_us, bool& produced) {
  produced = false;
  Error e;
  const bool queued = queued_ & (1u << s);
  switch (s) {
    case kAccel:
      e = queued ? accel_.accept(finish_queued(s), bursts_[s]) : accel_.fetch();
      produced = e == Error::kNone;
      return e;
    case kGyro:
      e = queued ? gyro_.accept(finish_queued(s), bursts_[s]) : gyro_.fetch();
      produced = e == Error::kNone && gyro_.new_data();
      return e;
    case kMag:
      e = queued ? mag_.accept(finish_queued(s), bursts_[s]) : mag_.fetch();
      produced = e == Error::kNone && mag_.new_data();
      return e;
    default: {
      uint8_t before = baro_.samples();
      e = baro_.step(now_us);
      produced = baro_.samples() != before;
      return e;
    }
  }
}

void Imu::record_ok(uint8_t s) { link(s).health().consecutive_failures = 0; }

void Imu::record_failure(uint8_t s, Error e, uint32_t now_us) {
  Health& h = link(s).health();
  h.last_error = e;
  if (h.consecutive_failures != 0xFF) ++h.consecutive_failures;
  // A chip found in its power-on state needs its init again, now; bus failures get a few
  // chances first (one lost byte should not drop a sensor).
  bool chip_reset = e == Error::kConfigLost || e == Error::kStale;
  if (h.healthy && (chip_reset || h.consecutive_failures >= config_.failures_to_unhealthy)) {
    h.healthy = false;
    healthy_ &= (uint8_t) ~(1u << s);
    next_probe_us_[s] = chip_reset ? now_us : now_us + config_.reprobe_interval_us;
    if (!chip_reset) {
      recovery_wanted_ = true;
      saturating_increment(h.recoveries);
    }
  }
}

void Imu::reprobe(uint32_t now_us) {
  for (uint8_t k = 0; k < kSensorCount; ++k) {
    uint8_t s = (uint8_t)((probe_next_ + k) % kSensorCount);
    if (!(config_.enabled & (1u << s)) || (healthy_ & (1u << s))) continue;
    if (!hal::time_reached(now_us, next_probe_us_[s])) continue;
    probe_next_ = (uint8_t)((s + 1) % kSensorCount);
    Link& l = link(s);
    Error e = init_sensor(s);
    Health& h = l.health();
    if (e == Error::kNone) {
      h.healthy = true;
      h.consecutive_failures = 0;
      h.last_error = Error::kNone;
      healthy_ |= (uint8_t)(1u << s);
      if (ever_initialized_ & (1u << s)) saturating_increment(h.reinits);
      ever_initialized_ |= (uint8_t)(1u << s);
    } else {
      h.last_error = e;
      next_probe_us_[s] = now_us + config_.reprobe_interval_us;
      if (bus_fault(h.last_status) && e == Error::kBus) {
        bus_faulted_ = true;
        recovery_wanted_ = true;
      }
    }
    return;  // one re-probe per fetch bounds its cost
  }
}

void Imu::fetch(uint32_t now_us) {
  t_us_ = now_us;
  fresh_ = 0;
  bus_faulted_ = false;
  bool mag_turn = turn_ == 0;
  // The barometer takes the compass's off-turns, and its turns too when no compass is read.
  bool mag_read = (config_.enabled & quad::kSensorMag) && (healthy_ & quad::kSensorMag);
  bool baro_turn = !mag_turn || config_.mag_every == 1 || !mag_read;
  turn_ = (uint8_t)((turn_ + 1) % config_.mag_every);

  for (uint8_t s = 0; s < kSensorCount; ++s) {
    uint8_t bit = (uint8_t)(1u << s);
    if (!(config_.enabled & bit) || !(healthy_ & bit)) continue;
    if (s == kMag && !mag_turn) continue;
    if (s == kBaro && (!baro_turn || !baro_.due(now_us))) continue;
    if (bus_faulted_) {
      // The bus just timed out: another transfer would most likely cost another deadline.
      record_failure(s, Error::kBus, now_us);
      continue;
    }
    bool produced = false;
    Error e = fetch_sensor(s, now_us, produced);
    if (e == Error::kNone) {
      record_ok(s);
      if (produced) fresh_ |= bit;
    } else {
      if (produced) fresh_ |= bit;  // a barometer result read before the next start failed
      record_failure(s, e, now_us);
      if (e == Error::kBus && bus_fault(link(s).health().last_status)) bus_faulted_ = true;
    }
  }

  // Queued reads this fetch did not take (a bus fault before them, a sensor gone unhealthy).
  discard_queued();
  if (!bus_faulted_) reprobe(now_us);

  if (recovery_wanted_ &&
      (!recovered_once_ || hal::time_diff(now_us, last_recovery_us_) >= (int32_t)config_.recovery_interval_us)) {
    hal::i2c::recover_bus();
    recovery_wanted_ = false;
    recovered_once_ = true;
    last_recovery_us_ = now_us;
    saturating_increment(recoveries_);
  }
  queue_next();
}

void Imu::get(quad::ImuSample& out) const {
  out.accel_m_s2 = to_body(config_.orientation, accel_.get_m_s2());
  out.gyro_rad_s = to_body(config_.orientation, gyro_.get_rad_s());
  out.mag_gauss = to_body(config_.orientation, mag_.get_gauss());
  out.t_us = t_us_;
  out.healthy = healthy_;
}

bool Imu::get_baro(quad::BaroSample& out) {
  bool was_fresh = baro_.fresh();
  baro_.get(out);
  return was_fresh;
}

}  // namespace imu
