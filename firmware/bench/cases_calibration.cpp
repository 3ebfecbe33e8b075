// SPDX-License-Identifier: BSD-3-Clause
// cases_calibration.cpp - libs/calibration (what runs every loop and what runs once per
// procedure) and libs/storage.

#include "bench.h"
#include "calibration.h"
#include "hal/eeprom.h"
#include "storage.h"

namespace {
volatile float g_v[6] = {0.21f, -0.05f, 0.43f, 0.3f, -0.2f, -9.7f};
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
  // Points on a sphere-ish path, so the solve has a well-posed system to work on.
  BENCH_CASE("calibration.ellipsoid_add", 26, {
    const float t = (float)bench_i * 0.5f;
    const quad::Vec3f m = {g_v[0] + 0.5f * (float)((bench_i % 3) - 1), g_v[1] + 0.4f * (float)((bench_i / 3 % 3) - 1),
                           g_v[2] + 0.45f * (float)((bench_i / 9 % 3) - 1) + 0.01f * t};
    fit.add(m);
  });
  BENCH_CASE("calibration.ellipsoid_solve", 1, { bench::keep(fit.solve().residual); });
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
