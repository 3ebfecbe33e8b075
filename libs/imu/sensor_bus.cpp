// SPDX-License-Identifier: BSD-3-Clause
#include "sensor_bus.h"

#include "hal/progmem.h"

namespace imu {

const char* error_name(Error error) {
  switch (error) {
    case Error::kNone: return PSTR("ok");
    case Error::kBus: return PSTR("bus");
    case Error::kWrongChipId: return PSTR("wrong-chip-id");
    case Error::kBadCalibration: return PSTR("bad-calibration");
    case Error::kConfigLost: return PSTR("config-lost");
    case Error::kStale: return PSTR("stale");
    case Error::kBadData: return PSTR("bad-data");
    case Error::kBadConfig: return PSTR("bad-config");
    case Error::kNotInitialized: return PSTR("not-initialized");
  }
  return PSTR("?");
}

void Link::set_bus_clock_hz(uint32_t hz) {
  if (hz < 10000) hz = 10000;  // below that a byte would not fit the 8-bit budget; no GY-80 runs so slow
  // 9 bit times per byte, doubled to keep the half microsecond of 400 kHz.
  uint32_t x2 = (18000000UL + hz - 1) / hz;
  byte_us_x2_ = (uint8_t)(x2 > 255 ? 255 : x2);
}

uint16_t Link::timeout_us(uint8_t bytes) const {
  // 1.5 x wire time (x2 stored, so x3/4), plus a base for START/STOP and the CPU's polling.
  uint32_t t = kTimeoutBaseUs + ((uint32_t)bytes * byte_us_x2_ * 3u + 3u) / 4u;
  return (uint16_t)(t > 0xFFFF ? 0xFFFF : t);
}

hal::i2c::Status Link::account(hal::i2c::Status status) {
  Health& h = health_;
  saturating_increment(h.transfers);
  h.last_status = status;
  switch (status) {
    case hal::i2c::Status::kOk: return status;
    case hal::i2c::Status::kAddressNack:
    case hal::i2c::Status::kDataNack: saturating_increment(h.nacks); break;
    case hal::i2c::Status::kTimeout:
    case hal::i2c::Status::kBusError:
    case hal::i2c::Status::kArbitrationLost: saturating_increment(h.timeouts); break;
    case hal::i2c::Status::kBadArgument: break;
  }
  saturating_increment(h.failures);
  h.last_error = Error::kBus;
  return status;
}

void Link::count_failure(Error error) {
  saturating_increment(health_.failures);
  health_.last_error = error;
}

Error Link::check_id(uint8_t reg, uint8_t expected) {
  uint8_t id = 0;
  if (read(reg, &id, 1) != hal::i2c::Status::kOk) return Error::kBus;
  return id == expected ? Error::kNone : fail(Error::kWrongChipId);
}

void TriaxialSensor::store_le(const uint8_t* p) {
  for (uint8_t i = 0; i < 3; ++i) raw_[i] = (int16_t)((uint16_t)p[2 * i] | ((uint16_t)p[2 * i + 1] << 8));
}

hal::i2c::Status Link::read(uint8_t reg, uint8_t* data, uint8_t length) {
  // SLA+W, register, SLA+R, data.
  return account(hal::i2c::read_registers(address_, reg, data, length, timeout_us((uint8_t)(length + 3))));
}

bool Link::queue(hal::i2c::ReadJob& job, uint8_t reg, uint8_t* data, uint8_t length) const {
  return hal::i2c::queue_read(job, address_, reg, data, length, timeout_us((uint8_t)(length + 3)));
}

hal::i2c::Status Link::write(uint8_t reg, uint8_t value) {
  return account(hal::i2c::write_register(address_, reg, value, timeout_us(3)));
}

}  // namespace imu
