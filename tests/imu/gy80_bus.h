// SPDX-License-Identifier: BSD-3-Clause
// gy80_bus.h - the four chip models on the host HAL's emulated TWI bus, with their time kept on
// the simulated clock: each bus event first moves the model to the clock's present, so
// conversions and data rates run on the same time the driver sees.
#pragma once

#include <gtest/gtest.h>

#include "fake_hal.h"
#include "gy80_board.h"
#include "hal/clock.h"
#include "hal/i2c.h"

namespace testbus {

inline uint64_t now_us() { return hal::fake::clock_total_ticks() / hal::clock::kTicksPerUs; }

class Synced : public hal::fake::I2cDevice {
 public:
  explicit Synced(devices::RegisterDevice* model) : model_(model) {}
  bool on_start(bool read) override {
    sync();
    return model_->on_start(read);
  }
  bool on_write(uint8_t byte) override {
    sync();
    return model_->on_write(byte);
  }
  uint8_t on_read(bool ack) override {
    sync();
    return model_->on_read(ack);
  }
  void on_stop() override { model_->on_stop(); }

 private:
  void sync() { model_->set_time_us(now_us()); }
  devices::RegisterDevice* model_;
};

class Gy80Bus : public ::testing::Test {
 protected:
  void SetUp() override {
    hal::fake::reset();
    hal::clock::init();
    hal::i2c::init(400000);
    attach(devices::Adxl345Model::kAddress);
    attach(devices::L3g4200dModel::kAddress);
    attach(devices::Hmc5883lModel::kAddress);
    attach(devices::Bmp085Model::kAddress);
  }
  void attach(uint8_t address) { hal::fake::i2c_attach(address, synced(address)); }
  void detach(uint8_t address) { hal::fake::i2c_detach(address); }
  Synced* synced(uint8_t address) {
    switch (address) {
      case devices::Adxl345Model::kAddress: return &accel_;
      case devices::L3g4200dModel::kAddress: return &gyro_;
      case devices::Hmc5883lModel::kAddress: return &mag_;
      default: return &baro_;
    }
  }
  // Simulated time passes (the models follow at the next bus event, or now).
  void advance_us(uint64_t us) {
    hal::fake::clock_advance_us(us);
    board.set_time_us(now_us());
  }

  devices::Gy80Board board;
  Synced accel_{&board.accel}, gyro_{&board.gyro}, mag_{&board.mag}, baro_{&board.baro};
};

}  // namespace testbus
