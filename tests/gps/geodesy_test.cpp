// SPDX-License-Identifier: BSD-3-Clause
// Geodesy: hand-checkable cases, published worked examples, and the float-versus-double error
// study the AVR needs (its double is a 32-bit float; the host's float arithmetic is the same
// IEEE single precision, so float results here stand for the AVR's up to a few ulp of libm).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "gps.h"

namespace {

using gps::Location;

constexpr double kR = 6371009.0;
constexpr double kPiD = 3.14159265358979323846;

Location loc(double lat_deg, double lon_deg) {
  return {(int32_t)std::llround(lat_deg * 1e7), (int32_t)std::llround(lon_deg * 1e7)};
}
Location dm(int lat_d, double lat_m, int lon_d, double lon_m) {  // degrees and minutes, signed
  double lat = std::abs(lat_d) + lat_m / 60.0, lon = std::abs(lon_d) + lon_m / 60.0;
  return loc(lat_d < 0 ? -lat : lat, lon_d < 0 ? -lon : lon);
}

// Reference: the spherical law of cosines' well-conditioned cousin, Vincenty's special case for a
// sphere, in double (a different formula from the library's haversine).
double ref_central_angle(const Location& a, const Location& b) {
  const double k = kPiD / 180.0 * 1e-7;
  double p1 = a.lat_e7 * k, p2 = b.lat_e7 * k, dl = (double)((int64_t)b.lon_e7 - a.lon_e7) * k;
  double y =
      std::hypot(std::cos(p2) * std::sin(dl), std::cos(p1) * std::sin(p2) - std::sin(p1) * std::cos(p2) * std::cos(dl));
  double x = std::sin(p1) * std::sin(p2) + std::cos(p1) * std::cos(p2) * std::cos(dl);
  return std::atan2(y, x);
}
double ref_distance_m(const Location& a, const Location& b) { return kR * ref_central_angle(a, b); }
double ref_course_deg(const Location& a, const Location& b) {
  const double k = kPiD / 180.0 * 1e-7;
  double p1 = a.lat_e7 * k, p2 = b.lat_e7 * k, dl = (double)((int64_t)b.lon_e7 - a.lon_e7) * k;
  double c = std::atan2(std::sin(dl) * std::cos(p2),
                        std::cos(p1) * std::sin(p2) - std::sin(p1) * std::cos(p2) * std::cos(dl)) *
             180.0 / kPiD;
  return c < 0 ? c + 360.0 : c;
}
double angle_diff_deg(double a, double b) {
  double d = std::fmod(a - b + 540.0, 360.0) - 180.0;
  return std::abs(d);
}

// What TinyGPS++'s helpers compute on an AVR: float degrees in, float trigonometry, the
// difference of longitudes taken in float (written here from the formula, in float only).
float naive_distance_m(float lat1, float lon1, float lat2, float lon2) {
  const float k = 3.14159265f / 180.0f;
  float dl = (lon1 - lon2) * k;
  float s1 = sinf(lat1 * k), c1 = cosf(lat1 * k), s2 = sinf(lat2 * k), c2 = cosf(lat2 * k);
  float a = c1 * s2 - s1 * c2 * cosf(dl);
  float y = sqrtf(a * a + (c2 * sinf(dl)) * (c2 * sinf(dl)));
  float x = s1 * s2 + c1 * c2 * cosf(dl);
  return atan2f(y, x) * 6371009.0f;
}
float naive_course_deg(float lat1, float lon1, float lat2, float lon2) {
  const float k = 3.14159265f / 180.0f;
  float dl = (lon2 - lon1) * k;
  float a =
      atan2f(sinf(dl) * cosf(lat2 * k), cosf(lat1 * k) * sinf(lat2 * k) - sinf(lat1 * k) * cosf(lat2 * k) * cosf(dl));
  float deg = a / k;
  return deg < 0.0f ? deg + 360.0f : deg;
}
float deg_f(int32_t e7) { return (float)((double)e7 * 1e-7); }  // a fix as a float of degrees

TEST(Geodesy, OneDegreeAlongAMeridianAndTheEquator) {
  const double one_degree_m = kR * kPiD / 180.0;  // 111,195.08 m
  EXPECT_NEAR(gps::distance_between_m(loc(0, 0), loc(1, 0)), one_degree_m, 0.5);
  EXPECT_NEAR(gps::distance_between_m(loc(0, 0), loc(0, 1)), one_degree_m, 0.5);
  EXPECT_NEAR(gps::distance_between_m(loc(45, 10), loc(46, 10)), one_degree_m, 0.5);
  // At 60 degrees a step of longitude is half as long (over 0.001 degree the great circle and
  // the parallel differ by far less than a millimetre).
  EXPECT_NEAR(gps::distance_between_m(loc(60, 10), loc(60, 10.001)), 0.001 * one_degree_m * 0.5, 0.01);
  EXPECT_EQ(gps::distance_between_m(loc(12.3, 45.6), loc(12.3, 45.6)), 0.0f);
}

TEST(Geodesy, CoursesOfTheCardinalDirections) {
  const Location o = loc(10, 20);
  EXPECT_NEAR(gps::course_to_deg(o, loc(11, 20)), 0.0, 1e-4);
  EXPECT_NEAR(gps::course_to_deg(o, loc(9, 20)), 180.0, 1e-4);
  EXPECT_NEAR(gps::course_to_deg(loc(0, 20), loc(0, 21)), 90.0, 1e-4);
  EXPECT_NEAR(gps::course_to_deg(loc(0, 20), loc(0, 19)), 270.0, 1e-4);
  EXPECT_EQ(gps::course_to_deg(o, o), 0.0f);
  for (const Location& to : {loc(11, 21), loc(9, 19), loc(-30, 150), loc(50, -100)}) {
    float c = gps::course_to_deg(o, to);
    EXPECT_GE(c, 0.0f);
    EXPECT_LT(c, 360.0f);
  }
}

TEST(Geodesy, AcrossTheAntimeridian) {
  const Location a = loc(0, 179.9), b = loc(0, -179.9);
  EXPECT_NEAR(gps::distance_between_m(a, b), 0.2 * kR * kPiD / 180.0, 0.5);
  EXPECT_NEAR(gps::course_to_deg(a, b), 90.0, 1e-3);
  EXPECT_NEAR(gps::course_to_deg(b, a), 270.0, 1e-3);
  EXPECT_EQ(gps::wrap_lon_diff_e7(1799000000, -1799000000), 2000000);
  EXPECT_EQ(gps::wrap_lon_diff_e7(-1799000000, 1799000000), -2000000);
  EXPECT_EQ(gps::wrap_lon_diff_e7(-1800000000, 1800000000), 0);  // the same meridian
  EXPECT_EQ(gps::wrap_lon_diff_e7(0, 1800000000), -1800000000);  // [-180, 180)
  EXPECT_EQ(gps::wrap_lon_diff_e7(0, 1234), 1234);
}

// Published worked examples.
TEST(Geodesy, KnownCityPairs) {
  // Ed Williams, Aviation Formulary: LAX (33 57'N 118 24'W) to JFK (40 38'N 73 47'W),
  // d = 0.623585 rad (2144 nm), initial true course 1.150035 rad (66 degrees).
  const Location lax = dm(33, 57, -118, 24), jfk = dm(40, 38, -73, 47);
  EXPECT_NEAR(gps::distance_between_m(lax, jfk) / kR, 0.623585, 2e-6);
  EXPECT_NEAR(gps::course_to_deg(lax, jfk), 1.150035 * 180.0 / kPiD, 2e-3);
  EXPECT_NEAR(gps::distance_between_m(lax, jfk) / kR * 180.0 * 60.0 / kPiD, 2144.0, 0.5);  // arc minutes
  // A commonly quoted haversine example: London (51.5, 0) to Arlington (38.8, -77.1) is
  // 5918.185064 km on a 6371 km sphere; on TinyGPS++'s 6371.009 km sphere it scales.
  const double london_arlington_m = 5918185.064 * 6371009.0 / 6371000.0;
  EXPECT_NEAR(gps::distance_between_m(loc(51.5, 0), loc(38.8, -77.1)), london_arlington_m, 10.0);
}

TEST(Geodesy, FloatErrorAgainstDoublePrinted) {
  struct Case {
    const char* what;
    Location a, b;
  };
  const Case cases[] = {
      {"LAX-JFK 3973 km", dm(33, 57, -118, 24), dm(40, 38, -73, 47)},
      {"London-Arlington 5918 km", loc(51.5, 0), loc(38.8, -77.1)},
      {"Sydney-Tokyo 7826 km", loc(-33.8688, 151.2093), loc(35.6762, 139.6503)},
      {"near-antipodal 19,900 km", loc(0.5, 0.3), loc(-0.4, 179.2)},
      {"1 m east at lon 179.99", loc(-27.2, 179.99), loc(-27.2, 179.99 + 1.0 / 98900.0)},
      {"10 m east at lon 100", loc(60.0, 100.0), loc(60.0, 100.0 + 10.0 / 55600.0)},
      {"10 m NE at lon -153", loc(41.5749702, -153.7505586), loc(41.5750338, -153.7504738)},
      {"100 m north at lon 120", loc(33.81, 120.35), loc(33.81 + 100.0 / 111195.0, 120.35)},
      {"100 m across 180", loc(5.0, 179.9995), loc(5.0, -179.9996)},
  };
  printf("%-26s %13s %13s %11s %11s %9s %9s\n", "case", "double m", "lib err m", "naive err m", "lib crs err",
         "naive crs", "");
  for (const Case& c : cases) {
    const double ref = ref_distance_m(c.a, c.b);
    const double lib = gps::distance_between_m(c.a, c.b);
    const double naive = naive_distance_m(deg_f(c.a.lat_e7), deg_f(c.a.lon_e7), deg_f(c.b.lat_e7), deg_f(c.b.lon_e7));
    const double ref_c = ref_course_deg(c.a, c.b);
    const double lib_c = gps::course_to_deg(c.a, c.b);
    const double naive_c = naive_course_deg(deg_f(c.a.lat_e7), deg_f(c.a.lon_e7), deg_f(c.b.lat_e7), deg_f(c.b.lon_e7));
    printf("%-26s %13.3f %13.4f %11.4f %10.4fd %8.3fd\n", c.what, ref, lib - ref, naive - ref,
           angle_diff_deg(lib_c, ref_c), angle_diff_deg(naive_c, ref_c));
    if (ref > 1e6) {
      // Long legs: float keeps a relative error near 1e-7 except close to the antipode.
      EXPECT_LT(std::abs(lib - ref) / ref, ref > 1.9e7 ? 2e-4 : 3e-6) << c.what;
      EXPECT_LT(angle_diff_deg(lib_c, ref_c), 0.01) << c.what;
    } else {
      // Short legs: integer differences keep them at millimetres anywhere on Earth.
      EXPECT_LT(std::abs(lib - ref), 0.005 + 1e-5 * ref) << c.what;
      EXPECT_LT(angle_diff_deg(lib_c, ref_c), 0.05) << c.what;
    }
  }
  // The reason for integers: float degrees near longitude 100 are 7.6e-6 degree apart, so the
  // naive form cannot even represent a 10 m step at 60 N exactly, and its products cancel.
  const Case& ten = cases[5];
  const double naive =
      naive_distance_m(deg_f(ten.a.lat_e7), deg_f(ten.a.lon_e7), deg_f(ten.b.lat_e7), deg_f(ten.b.lon_e7));
  EXPECT_GT(std::abs(naive - ref_distance_m(ten.a, ten.b)), 0.1);
}

// The navigator works in a local tangent plane: its flat distances and bearings must agree
// with the great circle over the few kilometres a quadcopter flies. The flat bearing is the
// course at the middle of the leg, which differs from the initial great-circle course by half
// the meridian convergence, (d / R) tan(lat) sin(course) / 2: 0.08 degree over 10 km at 60 N.
TEST(LocalFrame, AgreesWithTheGreatCircleNearTheOrigin) {
  printf("%-8s %-10s %12s %12s %12s\n", "lat", "offset m", "dist err m", "course err", "roundtrip");
  for (double lat0 : {0.0, 45.0, 60.0, -27.2}) {
    gps::LocalFrame f;
    const Location o = loc(lat0, 153.05);
    f.set_origin(o);
    for (double d : {10.0, 100.0, 1000.0, 10000.0}) {
      double worst_dist = 0, worst_course = 0;
      int worst_roundtrip = 0;
      for (int k = 0; k < 16; ++k) {
        const double bearing = k * 22.5 * kPiD / 180.0;
        // A point at distance d on that bearing, by the double direct formula on the sphere.
        const double d_ang = d / kR, p1 = lat0 * kPiD / 180.0;
        const double p2 =
            std::asin(std::sin(p1) * std::cos(d_ang) + std::cos(p1) * std::sin(d_ang) * std::cos(bearing));
        const double l2 = 153.05 * kPiD / 180.0 + std::atan2(std::sin(bearing) * std::sin(d_ang) * std::cos(p1),
                                                             std::cos(d_ang) - std::sin(p1) * std::sin(p2));
        const Location p = loc(p2 * 180.0 / kPiD, l2 * 180.0 / kPiD);
        float n = 0, e = 0;
        f.to_ne_m(p, n, e);
        worst_dist = std::max(worst_dist, std::abs(std::hypot((double)n, (double)e) - ref_distance_m(o, p)));
        worst_course = std::max(worst_course,
                                angle_diff_deg(std::atan2((double)e, (double)n) * 180.0 / kPiD, ref_course_deg(o, p)));
        const Location back = f.from_ne_m(n, e);
        worst_roundtrip = std::max(worst_roundtrip,
                                   (int)std::max(std::abs(back.lat_e7 - p.lat_e7), std::abs(back.lon_e7 - p.lon_e7)));
      }
      printf("%-8.1f %-10.0f %12.5f %11.5fd %9d e-7\n", lat0, d, worst_dist, worst_course, worst_roundtrip);
      EXPECT_LT(worst_dist, d <= 1000.0 ? 0.01 : 0.5) << lat0 << " " << d;
      const double half_convergence_deg = 0.5 * d / kR * std::abs(std::tan(lat0 * kPiD / 180.0)) * 180.0 / kPiD;
      EXPECT_LT(worst_course, 1.01 * half_convergence_deg + 1e-3) << lat0 << " " << d;
      EXPECT_LE(worst_roundtrip, d <= 1000.0 ? 2 : 20) << lat0 << " " << d;
    }
  }
}

TEST(LocalFrame, HandlesTheAntimeridianAndReportsOrigin) {
  gps::LocalFrame f;
  EXPECT_FALSE(f.has_origin());
  f.set_origin(loc(0, 179.9995));
  EXPECT_TRUE(f.has_origin());
  float n = 1, e = 0;
  f.to_ne_m(loc(0, -179.9995), n, e);
  EXPECT_NEAR(e, 0.001 * kR * kPiD / 180.0, 0.01);
  EXPECT_NEAR(n, 0.0, 1e-6);
  const Location back = f.from_ne_m(0.0f, e);
  EXPECT_NEAR(back.lon_e7, -1799995000, 2);
  const Location far_off = f.from_ne_m(NAN, 1e30f);  // garbage in: the origin, not UB
  EXPECT_EQ(far_off.lat_e7, f.origin().lat_e7);
}

TEST(Cardinal, SixteenPoints) {
  const char* names[16] = {"N", "NNE", "NE", "ENE", "E", "ESE", "SE", "SSE",
                           "S", "SSW", "SW", "WSW", "W", "WNW", "NW", "NNW"};
  char out[4];
  for (int i = 0; i < 16; ++i) {
    for (double off : {-11.2, 0.0, 11.2}) {
      const float course = (float)(i * 22.5 + off);
      gps::cardinal(course, out);
      EXPECT_STREQ(out, names[i]) << course;
      EXPECT_EQ(gps::cardinal_index(course), i) << course;
    }
  }
  gps::cardinal(11.3f, out);
  EXPECT_STREQ(out, "NNE");
  gps::cardinal(359.9f, out);
  EXPECT_STREQ(out, "N");
  gps::cardinal(-22.5f, out);
  EXPECT_STREQ(out, "NNW");
  gps::cardinal(720.0f + 90.0f, out);
  EXPECT_STREQ(out, "E");
  gps::cardinal(NAN, out);
  EXPECT_STREQ(out, "N");
  gps::cardinal(INFINITY, out);
  EXPECT_STREQ(out, "N");
}

}  // namespace
