// SPDX-License-Identifier: BSD-3-Clause
#include "orientation.h"

namespace imu {
namespace {
float axis(const quad::Vec3f& v, uint8_t index) { return index == 0 ? v.x : index == 1 ? v.y : v.z; }
float& axis(quad::Vec3f& v, uint8_t index) { return index == 0 ? v.x : index == 1 ? v.y : v.z; }
uint8_t source(int8_t f) { return (uint8_t)((f < 0 ? -f : f) - 1); }
}  // namespace

bool valid(const Orientation& o) {
  uint8_t seen = 0;
  for (uint8_t i = 0; i < 3; ++i) {
    int8_t f = o.from[i];
    if (f == 0 || f > 3 || f < -3) return false;
    seen |= (uint8_t)(1u << source(f));
  }
  return seen == 7;
}

quad::Vec3f to_body(const Orientation& o, const quad::Vec3f& chip) {
  quad::Vec3f body;
  for (uint8_t i = 0; i < 3; ++i) {
    float v = axis(chip, source(o.from[i]));
    axis(body, i) = o.from[i] < 0 ? -v : v;
  }
  return body;
}

quad::Vec3f to_chip(const Orientation& o, const quad::Vec3f& body) {
  quad::Vec3f chip = {0.0f, 0.0f, 0.0f};
  for (uint8_t i = 0; i < 3; ++i) {
    float v = axis(body, i);
    axis(chip, source(o.from[i])) = o.from[i] < 0 ? -v : v;
  }
  return chip;
}

}  // namespace imu
