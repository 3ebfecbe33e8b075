// SPDX-License-Identifier: BSD-3-Clause
// geodesy.cpp - great-circle distance and course, compass names, local tangent-plane offsets.
//
// Everything is float (double is float on the AVR), so the formulas are chosen for float:
// differences of positions are taken in exact integers first and only the (small) differences
// become floats. TinyGPS++ subtracts float degrees and uses the Vincenty form; on a 24-bit
// mantissa that loses up to 0.85 m of every longitude near 100 degrees before any trigonometry,
// and its cos/sin products cancel catastrophically over short distances. The tests print the
// errors of both against double.
#include <math.h>

#include "gps.h"

namespace gps {
namespace {

constexpr float kPi = 3.14159265f;
constexpr float kRadPerE7 = kPi / 180.0f / 1e7f;
constexpr float kMetresPerE7 = kEarthRadiusM * kRadPerE7;  // 1.11195 cm along a meridian

// b - a of two latitudes, exact for any two valid ones (|diff| <= 1.8e9 < 2^31); wraps rather
// than overflows for garbage.
int32_t lat_diff_e7(int32_t a, int32_t b) { return (int32_t)((uint32_t)b - (uint32_t)a); }

int32_t round_to_i32(float x) {
  if (!(x > -1.8e9f && x < 1.8e9f)) return 0;  // NaN or beyond half a turn: no change
  return x >= 0 ? (int32_t)(x + 0.5f) : -(int32_t)(-x + 0.5f);
}

char cardinal_letter(uint8_t quarter) {  // 0 N, 1 E, 2 S, 3 W
  return quarter == 0 ? 'N' : quarter == 1 ? 'E' : quarter == 2 ? 'S' : 'W';
}

}  // namespace

int32_t wrap_lon_diff_e7(int32_t a_e7, int32_t b_e7) {
  const int64_t kHalfTurn = 180LL * kE7PerDegree;
  int64_t d = (int64_t)b_e7 - (int64_t)a_e7;
  while (d >= kHalfTurn) d -= 2 * kHalfTurn;
  while (d < -kHalfTurn) d += 2 * kHalfTurn;
  return (int32_t)d;
}

float distance_between_m(const Location& from, const Location& to) {
  const float dlat = (float)lat_diff_e7(from.lat_e7, to.lat_e7) * kRadPerE7;
  const float dlon = (float)wrap_lon_diff_e7(from.lon_e7, to.lon_e7) * kRadPerE7;
  const float s_lat = sinf(0.5f * dlat);
  const float s_lon = sinf(0.5f * dlon);
  const float cos_product = cosf((float)from.lat_e7 * kRadPerE7) * cosf((float)to.lat_e7 * kRadPerE7);
  float h = s_lat * s_lat + cos_product * s_lon * s_lon;  // haversine of the central angle
  if (h > 1.0f) h = 1.0f;
  if (h < 0.0f) h = 0.0f;
  return 2.0f * kEarthRadiusM * atan2f(sqrtf(h), sqrtf(1.0f - h));
}

float course_to_deg(const Location& from, const Location& to) {
  const float dlat = (float)lat_diff_e7(from.lat_e7, to.lat_e7) * kRadPerE7;
  const float dlon = (float)wrap_lon_diff_e7(from.lon_e7, to.lon_e7) * kRadPerE7;
  const float lat1 = (float)from.lat_e7 * kRadPerE7;
  const float cos_lat2 = cosf((float)to.lat_e7 * kRadPerE7);
  const float s_lon = sinf(0.5f * dlon);
  // atan2(sin dlon cos lat2, cos lat1 sin lat2 - sin lat1 cos lat2 cos dlon), with the second
  // argument rewritten as sin(dlat) + 2 sin lat1 cos lat2 sin^2(dlon/2) so that nothing cancels
  // when the points are close.
  const float y = sinf(dlon) * cos_lat2;
  const float x = sinf(dlat) + 2.0f * sinf(lat1) * cos_lat2 * s_lon * s_lon;
  float deg = atan2f(y, x) * (180.0f / kPi);
  if (deg < 0.0f) deg += 360.0f;
  if (deg >= 360.0f) deg -= 360.0f;
  return deg;
}

uint8_t cardinal_index(float course_deg) {
  float c = fmodf(course_deg, 360.0f);
  if (!(c == c)) return 0;  // NaN, infinity
  if (c < 0.0f) c += 360.0f;
  return (uint8_t)((uint8_t)((c + 11.25f) * (1.0f / 22.5f)) & 15u);
}

void cardinal(float course_deg, char out[4]) {
  const uint8_t i = cardinal_index(course_deg);
  uint8_t n = 0;
  if ((i & 3u) == 0) {  // N E S W
    out[n++] = cardinal_letter((uint8_t)(i / 4u));
  } else if ((i & 3u) == 2) {  // NE SE SW NW
    out[n++] = (i == 2 || i == 14) ? 'N' : 'S';
    out[n++] = (i == 2 || i == 6) ? 'E' : 'W';
  } else {  // NNE ENE ESE SSE SSW WSW WNW NNW: the nearer cardinal, then the intercardinal
    const uint8_t inter = (uint8_t)((i / 4u) * 4u + 2u);
    out[n++] = cardinal_letter((uint8_t)(((i + 2u) / 4u) & 3u));
    out[n++] = (inter == 2 || inter == 14) ? 'N' : 'S';
    out[n++] = (inter == 2 || inter == 6) ? 'E' : 'W';
  }
  out[n] = '\0';
}

void LocalFrame::set_origin(const Location& origin) {
  origin_ = origin;
  const float lat0 = (float)origin.lat_e7 * kRadPerE7;
  const float c = cosf(lat0);
  m_per_e7_east_ = kMetresPerE7 * c;
  // d(cos lat)/d(lat) = -sin lat: the east scale at the midpoint of origin and point, to first
  // order. Without it a point 1 km north at 45 degrees would be 0.16 m off per km east.
  east_slope_per_e7_ = c > 1e-3f ? -0.5f * sinf(lat0) / c * kRadPerE7 : 0.0f;
  has_origin_ = true;
}

void LocalFrame::to_ne_m(const Location& p, float& north_m, float& east_m) const {
  const float dlat_e7 = (float)lat_diff_e7(origin_.lat_e7, p.lat_e7);
  north_m = dlat_e7 * kMetresPerE7;
  east_m = (float)wrap_lon_diff_e7(origin_.lon_e7, p.lon_e7) * m_per_e7_east_ * (1.0f + east_slope_per_e7_ * dlat_e7);
}

Location LocalFrame::from_ne_m(float north_m, float east_m) const {
  const float dlat_e7 = north_m * (1.0f / kMetresPerE7);
  const float east_scale = m_per_e7_east_ * (1.0f + east_slope_per_e7_ * dlat_e7);
  const float dlon_e7 = east_scale > 1e-9f ? east_m / east_scale : 0.0f;
  Location p;
  int64_t lat = (int64_t)origin_.lat_e7 + round_to_i32(dlat_e7);
  if (lat > 90LL * kE7PerDegree) lat = 90LL * kE7PerDegree;
  if (lat < -90LL * kE7PerDegree) lat = -90LL * kE7PerDegree;
  p.lat_e7 = (int32_t)lat;
  // b - a with a = -origin is origin + offset, wrapped into [-180, 180) degrees.
  p.lon_e7 = wrap_lon_diff_e7(-origin_.lon_e7, round_to_i32(dlon_e7));
  return p;
}

void ground_velocity_ne_m_s(const NmeaParser& parser, float& north_m_s, float& east_m_s) {
  const float course_rad = (float)parser.course_cdeg() * (3.14159265f / 18000.0f);
  const float speed = parser.speed_m_s();
  north_m_s = speed * cosf(course_rad);
  east_m_s = speed * sinf(course_rad);
}

}  // namespace gps
