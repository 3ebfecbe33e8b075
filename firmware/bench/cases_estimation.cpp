// SPDX-License-Identifier: BSD-3-Clause
// cases_estimation.cpp - libs/imu, libs/filters, libs/attitude and libs/altitude.

#include <math.h>

#include "altitude.h"
#include "attitude.h"
#include "bench.h"
#include "bmp085.h"
#include "filters.h"
#include "imu.h"

namespace {
volatile float g_in[12] = {0.02f, -0.01f, 0.3f, 0.5f, -1.2f, -9.7f, 0.21f, -0.05f, 0.43f, 0.01f, 100012.0f, 99987.0f};
volatile int32_t g_ut = 27898, g_up = 23843;
}  // namespace

void bench_estimation_cases() {
  quad::Vec3f w = {g_in[0], g_in[1], g_in[2]};
  quad::Vec3f f = {g_in[3], g_in[4], g_in[5]};
  quad::Vec3f m = {g_in[6], g_in[7], g_in[8]};
  quad::Vec3f hard = {2 * f.x, 2 * f.y, 2 * f.z};  // 2 g: the accelerometer is gated off

  attitude::ComplementaryFilter cf;
  attitude::ComplementaryConfig cc;
  cf.configure(cc);
  cf.reset(f, 0.0f);
  BENCH_CASE("attitude.cf_euler_accel", 20, { cf.update(w, f, 0.01f); });
  BENCH_CASE("attitude.cf_euler_gated", 20, { cf.update(w, hard, 0.01f); });
  cc.kinematics = attitude::Kinematics::kPaperSmallAngle;
  cf.configure(cc);
  BENCH_CASE("attitude.cf_paper_accel", 20, { cf.update(w, f, 0.01f); });
  BENCH_CASE("attitude.correct_heading", 20, { cf.correct_heading(g_in[9], 0.02f); });
  attitude::HeadingConfig hc;
  BENCH_CASE("attitude.heading_rad_own_trig", 20, { bench::keep(attitude::heading_rad(hc, m, g_in[0], g_in[1])); });
  BENCH_CASE("attitude.tilt_from_accel", 20, { bench::keep(attitude::tilt_from_accel(f)); });

  BENCH_CASE("attitude.sinf", 20, { bench::keep(sinf(g_in[bench_i % 10])); });
  BENCH_CASE("attitude.sin_poly", 20, { bench::keep(attitude::sin_poly(g_in[bench_i % 10])); });

  attitude::Estimator est;
  est.configure(attitude::Estimator::Config());
  quad::ImuSample s = {f, w, m, 0, quad::kSensorAccel | quad::kSensorGyro | quad::kSensorMag};
  est.reset(s);
  BENCH_CASE("attitude.estimator_update", 20, { est.update(s, 0, 0.01f); });
  BENCH_CASE("attitude.estimator_update_compass", 20, { est.update(s, quad::kSensorMag, 0.01f); });
  // The firmware's 25 Hz corrections (config.h): four steps, one with the tilt correction, one
  // with the compass's, two with the gyro integration only (the mean step is a quarter of it).
  attitude::Estimator::Config slow;
  slow.tilt_interval_s = slow.heading_interval_s = 0.04f;
  attitude::Estimator est_slow;
  est_slow.configure(slow);
  est_slow.reset(s);
  BENCH_CASE("attitude.estimator_4_steps_25hz_corrections", 20, {
    for (uint8_t k = 0; k < 4; ++k) est_slow.update(s, (k & 1) ? quad::kSensorMag : 0, 0.01f);
  });
  BENCH_CASE("attitude.estimator_step_gyro_only", 20, { est_slow.update(s, 0, 0.001f); });
  // With the craft's own acceleration taken out of the accelerometer (a GPS fix's difference).
  attitude::Estimator est_gps = est;
  BENCH_CASE("attitude.set_earth_acceleration", 20, { est_gps.set_earth_acceleration(g_in[3], g_in[4], true); });
  BENCH_CASE("attitude.estimator_update_gps_accel", 20, { est_gps.update(s, 0, 0.01f); });
  attitude::GpsAcceleration ga;
  BENCH_CASE("attitude.gps_acceleration_add", 20,
             { ga.add_velocity(g_in[bench_i % 12], g_in[(bench_i + 1) % 12], 1000u * bench_i); });
  quad::BaroSample b = {g_in[10], 20.0f, 0};
  for (uint8_t i = 0; i < 20; ++i) est.update_baro(b);  // the start-point reference
  b.pressure_pa = g_in[11];                             // 25 Pa lower: about 2 m up
  BENCH_CASE("attitude.estimator_update_baro", 20, { est.update_baro(b); });

  // The height path of one iteration (libs/altitude): vertical acceleration from the filter's
  // kept trig, the estimator's prediction, a barometer correction (~1 in 3 iterations), altitude
  // hold, hover learning and the landing detector.
  static altitude::VerticalEstimator vz;
  vz.correct(g_in[10] * 1e-4f);
  BENCH_CASE("altitude.up_acceleration", 20,
             { bench::keep(altitude::up_acceleration_m_s2(f, g_in[0], 1.0f - g_in[0], g_in[1], 1.0f - g_in[1])); });
  BENCH_CASE("altitude.estimator_predict", 20, { vz.predict(g_in[bench_i % 6] * 0.1f, 0.01f); });
  BENCH_CASE("altitude.estimator_correct", 20, { vz.correct(g_in[10 + (bench_i & 1)] * 1e-4f); });
  static altitude::AltitudeHold hold;
  BENCH_CASE("altitude.hold_update_apply", 20, {
    hold.update(true, true, true, 3.0f + g_in[bench_i % 6], g_in[0], 0.01f, 0.5f + g_in[1]);
    quad::Setpoints sp = {0, 0, 0, 0.5f};
    bench::keep(hold.apply(sp, 0.55f));
  });
  static altitude::HoverLearner hover;
  BENCH_CASE("altitude.hover_learn", 20,
             { hover.update(0.55f + g_in[bench_i % 3], true, 3.0f, g_in[0], 0.999f, 0.01f); });
  static altitude::LandDetector land;
  BENCH_CASE("altitude.land_detector", 20,
             { bench::keep(land.update(quad::VerticalMode::kClimbRate, g_in[bench_i % 3], 0.4f, 0.55f, 10)); });
  bench::report_size(PSTR("altitude "), PSTR("VerticalEstimator"), sizeof(altitude::VerticalEstimator));

  attitude::GyroBiasCalibrator cal;
  cal.start();
  BENCH_CASE("attitude.gyro_bias_add", 20, { cal.add(w, f); });

  filters::LowPass1 lp;
  lp.design(10.0f, 100.0f);
  BENCH_CASE("filters.lowpass1_update", 100, { bench::keep(lp.update(g_in[bench_i % 12])); });
  filters::Butterworth2 bw;
  BENCH_CASE("filters.butterworth2_design", 5, { bench::keep(bw.design(10.0f, 100.0f)); });
  BENCH_CASE("filters.butterworth2_update", 100, { bench::keep(bw.update(g_in[bench_i % 12])); });
  filters::Vec3Filter<filters::Butterworth2> bw3;
  bw3.design(10.0f, 100.0f);
  BENCH_CASE("filters.butterworth2_vec3_update", 50, { bench::keep(bw3.update(f)); });

  imu::Imu imu;
  BENCH_CASE("imu.get_three_sensors", 20, {
    imu.get(s);
    bench::keep(s);
  });
  imu::Bmp085::Calibration c = {408, -72, -14383, 32741, 32757, 23153, 6190, 4, -32768, -8711, 2868};
  int32_t t_01c = 0, p_pa = 0;
  BENCH_CASE("imu.bmp085_compensate", 20, {
    imu::Bmp085::compensate(c, 0, g_ut, g_up, t_01c, p_pa);
    bench::keep(p_pa);
  });
}
