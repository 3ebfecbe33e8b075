// SPDX-License-Identifier: BSD-3-Clause
// cases_calibration.cpp - libs/calibration (what runs every loop and what runs once per
// procedure) and libs/storage.

#include <math.h>

#include "bench.h"
#include "calibration.h"
#include "hal/eeprom.h"
#include "storage.h"

namespace {
volatile float g_v[6] = {0.21f, -0.05f, 0.43f, 0.3f, -0.2f, -9.7f};
// "00" ... "49": the ellipsoid fit's steps, three characters each.
#define QUAD_TEN(d) d "0\0" d "1\0" d "2\0" d "3\0" d "4\0" d "5\0" d "6\0" d "7\0" d "8\0" d "9\0"
const char kStepNames[] PROGMEM = QUAD_TEN("0") QUAD_TEN("1") QUAD_TEN("2") QUAD_TEN("3") QUAD_TEN("4");
#undef QUAD_TEN
static_assert(sizeof(kStepNames) >= 3 * calibration::EllipsoidFit::kMaxSolveSteps, "a name per step");
}  // namespace

void bench_calibration_cases() {
  calibration::Calibration cal = calibration::defaults(stick_mapping::Config(), 1000, 2000);
  cal.accel_offset_m_s2 = {0.1f, -0.2f, 0.3f};
  cal.accel_scale = {1.01f, 0.99f, 1.02f};
  cal.hard_iron_gauss = {0.1f, -0.1f, 0.05f};
  calibration::Corrector corr;
  corr.configure(cal);
  quad::ImuSample s = {{g_v[3], g_v[4], g_v[5]}, {0.01f, 0.02f, 0.03f}, {g_v[0], g_v[1], g_v[2]}, 0, 0x0F};
  BENCH_CASE("calibration.correct_sample", 20, {
    corr.apply(s, 0x0F);
    bench::keep(s);
  });
  BENCH_CASE("calibration.correct_sample_no_new_compass", 20, {
    corr.apply(s, quad::kSensorAccel | quad::kSensorGyro);
    bench::keep(s);
  });
  cal.level_up = {0.0523f, -0.0349f, -0.998f};
  cal.done |= calibration::kDoneLevel;
  corr.configure(cal);
  BENCH_CASE("calibration.correct_sample_trimmed", 20, {
    corr.apply(s, 0x0F);
    bench::keep(s);
  });
  BENCH_CASE("calibration.correct_sample_trimmed_no_new_compass", 20, {
    corr.apply(s, quad::kSensorAccel | quad::kSensorGyro);
    bench::keep(s);
  });
  calibration::Calibration ideal = calibration::ideal_board(stick_mapping::Config(), 1000, 2000);
  calibration::Corrector none;
  none.configure(ideal);
  BENCH_CASE("calibration.correct_sample_ideal_board", 20, {
    none.apply(s, 0x0F);
    bench::keep(s);
  });
  BENCH_CASE("calibration.trim_rotation", 5, { corr.configure(cal); });

  calibration::StillWindow w;
  w.restart();
  const quad::Vec3f a = {g_v[3], g_v[4], g_v[5]};
  BENCH_CASE("calibration.still_window_add", 50, { bench::keep(w.add(a)); });

  calibration::EllipsoidFit fit;
  fit.reset();
  // Points on an ellipsoid (the 26 cube directions, stretched, about a hard-iron centre, a little
  // off the surface), so the solve runs every step of a fit that succeeds.
  quad::Vec3f points[26];
  for (uint8_t i = 0, k = 0; k < 27; ++k) {
    if (k == 13) continue;
    const float x = (float)(k % 3) - 1, y = (float)(k / 3 % 3) - 1, z = (float)(k / 9) - 1;
    const float n = sqrtf(x * x + y * y + z * z);
    const float off = 1.0f + 0.004f * (float)((k % 5) - 2);
    // The centre (hard iron) well inside the ellipsoid, as on a real craft (the quadric's form
    // x'Ax + 2v'x = 1 cannot hold an ellipsoid around a centre farther out than the field).
    points[i++] = {0.5f * g_v[0] + 0.50f * off * x / n, 2.0f * g_v[1] + 0.42f * off * y / n,
                   0.25f * g_v[2] + 0.46f * off * z / n};
  }
  BENCH_CASE("calibration.ellipsoid_add", 26, { fit.add(points[bench_i]); });
  calibration::EllipsoidFit stepped = fit;
  BENCH_CASE("calibration.ellipsoid_solve", 1, { bench::keep(fit.solve().residual); });
  // The same fit as the session runs it: one bounded step per loop iteration, each measured.
  stepped.begin_solve();
  calibration::EllipsoidFit::Result result;
  bool done = false;
  for (uint8_t k = 0; !done && k < calibration::EllipsoidFit::kMaxSolveSteps; ++k) {
    BENCH_CASE_NAMED(bench::announce(PSTR("calibration.ellipsoid_step_"), &kStepNames[3 * k], PSTR(""), 1), 1,
                     { done = stepped.solve_step(result); });
  }
  bench::keep(result.residual);
  bench::keep(result.ok);
  const float sym[6] = {g_v[0] + 2.0f, 0.1f, -0.05f, 1.8f, 0.07f, 2.2f};
  float e[3], v[9];
  BENCH_CASE("calibration.symmetric_eigen", 1, {
    calibration::symmetric_eigen(sym, e, v);
    bench::keep(e[0]);
  });

  const float g = calibration::kGravity_m_s2;
  const quad::Vec3f means[6] = {{g + 0.1f, 0, 0},   {-g + 0.1f, 0, 0}, {0, g * 1.01f, 0},
                                {0, -g * 1.01f, 0}, {0, 0, g - 0.2f},  {0, 0, -g - 0.2f}};
  // As the session runs it: two points per captured face, the solve after the sixth.
  calibration::SixPositionFit six;
  six.reset();
  BENCH_CASE("calibration.six_position_add_face", 6, {
    six.add(means[bench_i]);
    six.add(means[bench_i]);
  });
  BENCH_CASE("calibration.six_position_solve", 1, { bench::keep(six.solve(means, 6).residual_m_s2); });

  BENCH_CASE("storage.load_record", 1, { bench::keep((uint8_t)storage::load(calibration::kRecord, &cal)); });
  storage::Writer writer;
  writer.begin(calibration::kRecord, &cal);
  // A step that finds nothing to write scans kScanBytes cells (the chip is not written here:
  // the cells already hold the record after one blocking save).
  storage::save_blocking(calibration::kRecord, &cal);
  while (!hal::eeprom::ready()) {
  }
  BENCH_CASE("storage.writer_step_unchanged", 5, { bench::keep(writer.step()); });
}
