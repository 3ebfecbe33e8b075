// SPDX-License-Identifier: BSD-3-Clause
// libFuzzer: the IMU and the estimator fed by the chip models through a bus that corrupts what
// the fuzzer says: read bytes XORed with fuzz bytes, NACKed addresses, time jumps. Sensor
// garbage must give errors or held values, never a crash, UB, a hang or a non-finite state.
#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include <cstdlib>

#include "attitude.h"
#include "fake_hal.h"
#include "gy80_board.h"
#include "hal/clock.h"
#include "imu.h"

namespace {

struct Stream {
  const uint8_t* data;
  size_t size;
  size_t pos;
  uint8_t next() { return pos < size ? data[pos++] : 0; }
};
Stream g_stream;

class Corrupting : public hal::fake::I2cDevice {
 public:
  explicit Corrupting(devices::RegisterDevice* m) : m_(m) {}
  bool on_start(bool read) override {
    sync();
    if (g_stream.next() == 0xA5) return false;  // a dropped address now and then
    return m_->on_start(read);
  }
  bool on_write(uint8_t byte) override {
    sync();
    return m_->on_write(byte);
  }
  uint8_t on_read(bool ack) override {
    sync();
    return (uint8_t)(m_->on_read(ack) ^ g_stream.next());
  }
  void on_stop() override { m_->on_stop(); }

 private:
  void sync() { m_->set_time_us(hal::fake::clock_total_ticks() / 2); }
  devices::RegisterDevice* m_;
};

bool finite3(const quad::Vec3f& v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  g_stream = {data, size, 0};
  hal::fake::reset();
  hal::clock::init();
  devices::Gy80Board board;
  board.accel.set_specific_force_m_s2(0.3, -0.2, 9.7);
  board.gyro.set_rate_rad_s(0.01, -0.02, 0.03);
  board.mag.set_field_gauss(0.2, 0.05, -0.4);
  Corrupting a(&board.accel), g(&board.gyro), m(&board.mag), b(&board.baro);
  hal::fake::i2c_attach(0x53, &a);
  hal::fake::i2c_attach(0x69, &g);
  hal::fake::i2c_attach(0x1E, &m);
  hal::fake::i2c_attach(0x77, &b);

  imu::Imu imu;
  imu.init(imu::Config(), hal::clock::now_us());
  attitude::Estimator est;
  est.configure(attitude::Estimator::Config());
  attitude::GyroBiasCalibrator cal;
  cal.start();
  quad::ImuSample s;
  imu.get(s);
  est.reset(s);
  for (int i = 0; i < 64; ++i) {
    uint8_t jump = g_stream.next();
    uint64_t dt_us = 10000 + (jump == 0xFF ? 400000u : 0u);
    uint64_t t0 = hal::fake::clock_total_ticks() / 2;
    imu.fetch(hal::clock::now_us());
    uint64_t spent = hal::fake::clock_total_ticks() / 2 - t0;
    if (spent > 2500) abort();  // a fetch must stay bounded whatever the sensors say
    imu.get(s);
    if (!finite3(s.accel_m_s2) || !finite3(s.gyro_rad_s) || !finite3(s.mag_gauss)) abort();
    cal.add(s.gyro_rad_s, s.accel_m_s2);
    est.update(s, imu.fresh(), (float)dt_us * 1e-6f);
    quad::BaroSample bs;
    if (imu.get_baro(bs)) {
      if (!isfinite(bs.pressure_pa) || bs.pressure_pa < 30000.0f || bs.pressure_pa > 110000.0f) abort();
      est.update_baro(bs);
    }
    const quad::AttitudeState& st = est.state();
    if (!isfinite(st.roll_rad) || !isfinite(st.pitch_rad) || !isfinite(st.yaw_rad) || !isfinite(st.altitude_m)) {
      abort();
    }
    if (spent < dt_us) hal::fake::clock_advance_us(dt_us - spent);
  }
  return 0;
}
