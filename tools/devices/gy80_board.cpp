// SPDX-License-Identifier: BSD-3-Clause
#include "gy80_board.h"

namespace devices {

void Gy80Board::set_specific_force_m_s2(const quad::Vec3f& body) {
  quad::Vec3f c = imu::to_chip(orientation_, body);
  accel.set_specific_force_m_s2(c.x, c.y, c.z);
}

void Gy80Board::set_rates_rad_s(const quad::Vec3f& body) {
  quad::Vec3f c = imu::to_chip(orientation_, body);
  gyro.set_rate_rad_s(c.x, c.y, c.z);
}

void Gy80Board::set_field_gauss(const quad::Vec3f& body) {
  quad::Vec3f c = imu::to_chip(orientation_, body);
  mag.set_field_gauss(c.x, c.y, c.z);
}

namespace {
LinearErrors to_chip_errors(const imu::Orientation& o, const LinearErrors& body) {
  // Column j of P: the chip vector of body unit vector j.
  double p[3][3];
  for (int j = 0; j < 3; ++j) {
    quad::Vec3f e = {j == 0 ? 1.0f : 0.0f, j == 1 ? 1.0f : 0.0f, j == 2 ? 1.0f : 0.0f};
    quad::Vec3f c = imu::to_chip(o, e);
    p[0][j] = c.x;
    p[1][j] = c.y;
    p[2][j] = c.z;
  }
  LinearErrors chip;
  for (int i = 0; i < 3; ++i) {
    chip.offset[i] = 0;
    for (int k = 0; k < 3; ++k) chip.offset[i] += p[i][k] * body.offset[k];
    for (int j = 0; j < 3; ++j) {
      double v = 0;
      for (int k = 0; k < 3; ++k) {
        for (int l = 0; l < 3; ++l) v += p[i][k] * body.matrix[k][l] * p[j][l];
      }
      chip.matrix[i][j] = v;
    }
  }
  return chip;
}
}  // namespace

void Gy80Board::set_accel_errors(const LinearErrors& body) { accel.set_errors(to_chip_errors(orientation_, body)); }
void Gy80Board::set_mag_errors(const LinearErrors& body) { mag.set_errors(to_chip_errors(orientation_, body)); }

void Gy80Board::set_temperature_c(double t) {
  baro.set_temperature_c(t);
  gyro.set_temperature_c(t);
}

void Gy80Board::set_time_us(uint64_t t_us) {
  accel.set_time_us(t_us);
  gyro.set_time_us(t_us);
  mag.set_time_us(t_us);
  baro.set_time_us(t_us);
}

void Gy80Board::power_cycle() {
  accel.power_cycle();
  gyro.power_cycle();
  mag.power_cycle();
  baro.power_cycle();
}

RegisterDevice* Gy80Board::model(uint8_t address) {
  switch (address) {
    case Adxl345Model::kAddress: return &accel;
    case L3g4200dModel::kAddress: return &gyro;
    case Hmc5883lModel::kAddress: return &mag;
    case Bmp085Model::kAddress: return &baro;
    default: return nullptr;
  }
}

hal::fake::I2cDevice* Gy80Board::device(uint8_t address) { return model(address); }

}  // namespace devices
