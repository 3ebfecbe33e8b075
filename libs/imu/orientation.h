// SPDX-License-Identifier: BSD-3-Clause
// orientation.h - how the board's chip axes sit in the body frame (x forward, y right, z down):
// the one place a different mounting is configured.
//
// On the GY-80 (Geeetech 10DOF) the ADXL345, L3G4200D and HMC5883L are placed with their x, y
// and z axes parallel (MultiWii's GY_80 table maps all three from the same chip axes), so one
// signed permutation serves all three sensors.
#pragma once

#include <stdint.h>

#include "quad_types.h"

namespace imu {

// body axis i (x, y, z) = sign * chip axis |from[i]| (1 = x, 2 = y, 3 = z).
struct Orientation {
  int8_t from[3];
};

// Board x arrow forward, components up: chip z points up and chip y left, so body = (x, -y, -z).
// Level and still, the accelerometer then reads (0, 0, -9.81) as quad_types.h promises.
constexpr Orientation kGy80ArrowForwardComponentsUp = {{1, -2, -3}};
// Board y arrow forward, components up (MultiWii's GY_80 mounting): body = (y, x, -z).
constexpr Orientation kGy80YForwardComponentsUp = {{2, 1, -3}};
// Arrow forward, board upside down (components towards the ground): body = (x, y, z).
constexpr Orientation kGy80ArrowForwardComponentsDown = {{1, 2, 3}};

// True when `o` is a signed permutation of (1, 2, 3).
bool valid(const Orientation& o);

// Chip axes -> body frame.
quad::Vec3f to_body(const Orientation& o, const quad::Vec3f& chip);
// Body frame -> chip axes (for device models and the simulator: the exact inverse of to_body).
quad::Vec3f to_chip(const Orientation& o, const quad::Vec3f& body);

}  // namespace imu
