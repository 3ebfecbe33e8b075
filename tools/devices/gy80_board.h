// SPDX-License-Identifier: BSD-3-Clause
// gy80_board.h - the four GY-80 chip models at their addresses, fed with body-frame physics
// through the same imu::Orientation the firmware uses, so a simulated flight and the driver agree
// on the mounting by construction.
#pragma once

#include <stdint.h>

#include "adxl345_model.h"
#include "bmp085_model.h"
#include "hmc5883l_model.h"
#include "l3g4200d_model.h"
#include "orientation.h"
#include "quad_types.h"

namespace devices {

class Gy80Board {
 public:
  explicit Gy80Board(const imu::Orientation& orientation = imu::kGy80ArrowForwardComponentsUp)
      : orientation_(orientation) {}

  // Body frame (x forward, y right, z down). Specific force: (0, 0, -9.80665) level and still.
  void set_specific_force_m_s2(const quad::Vec3f& body);
  void set_rates_rad_s(const quad::Vec3f& body);
  void set_field_gauss(const quad::Vec3f& body);
  // Sensor errors given in the body frame (what a calibration in the body frame must find),
  // handed to the chips along their own axes: M_chip = P M_body P^T, offset_chip = P offset_body
  // with P the body -> chip permutation of the orientation.
  void set_accel_errors(const LinearErrors& body);
  void set_mag_errors(const LinearErrors& body);
  void set_pressure_pa(double p) { baro.set_pressure_pa(p); }
  void set_temperature_c(double t);

  void set_time_us(uint64_t t_us);
  void power_cycle();

  // The model answering at a 7-bit address, or null.
  hal::fake::I2cDevice* device(uint8_t address);
  RegisterDevice* model(uint8_t address);
  static constexpr uint8_t kAddresses[4] = {Adxl345Model::kAddress, L3g4200dModel::kAddress, Hmc5883lModel::kAddress,
                                            Bmp085Model::kAddress};

  Adxl345Model accel;
  L3g4200dModel gyro;
  Hmc5883lModel mag;
  Bmp085Model baro;

 private:
  imu::Orientation orientation_;
};

}  // namespace devices
