// SPDX-License-Identifier: BSD-3-Clause
// The accelerometer and compass fits on samples from the GY-80 chip models with known offsets,
// scales, misalignment and hard/soft iron, read through the real drivers on the emulated bus.
// Each recovers the errors within the bounds docs/calibration.md states, over noise seeds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <Eigen/Dense>

#include "calibration.h"
#include "gy80_bus.h"
#include "imu.h"

namespace {

using devices::LinearErrors;

constexpr double kPi = 3.14159265358979;

struct Mat3 {
  double m[3][3];
};
Mat3 rot_x(double a) { return {{{1, 0, 0}, {0, std::cos(a), -std::sin(a)}, {0, std::sin(a), std::cos(a)}}}; }
Mat3 rot_y(double a) { return {{{std::cos(a), 0, std::sin(a)}, {0, 1, 0}, {-std::sin(a), 0, std::cos(a)}}}; }
Mat3 rot_z(double a) { return {{{std::cos(a), -std::sin(a), 0}, {std::sin(a), std::cos(a), 0}, {0, 0, 1}}}; }
Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r.m[i][j] += a.m[i][k] * b.m[k][j];
  return r;
}
// Earth-frame vector into the body frame of a body-to-earth rotation r: r' v.
quad::Vec3f to_body(const Mat3& r, const double v[3]) {
  double b[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) b[i] += r.m[k][i] * v[k];
  return {(float)b[0], (float)b[1], (float)b[2]};
}

// Accelerometer errors: scales, a misalignment of about 1 deg between axes, offsets (~80 mg).
LinearErrors accel_errors() {
  LinearErrors e;
  e.matrix = {{{{1.03, 0.012, -0.008}}, {{-0.010, 0.97, 0.015}}, {{0.009, -0.011, 1.05}}}};
  e.offset = {{0.45, -0.6, 0.8}};
  return e;
}
// Compass: hard iron and a symmetric soft iron (15 % stretch, cross terms).
LinearErrors mag_errors() {
  LinearErrors e;
  e.matrix = {{{{1.10, 0.06, -0.03}}, {{0.06, 0.92, 0.04}}, {{-0.03, 0.04, 1.02}}}};
  e.offset = {{0.12, -0.08, 0.20}};
  return e;
}

class Fits : public testbus::Gy80Bus {
 protected:
  void SetUp() override {
    testbus::Gy80Bus::SetUp();
    ASSERT_TRUE(imu_.init(imu::Config(), 0).all_ok());
  }
  // One loop iteration with the craft at body-to-earth rotation r: specific force and field.
  quad::ImuSample sample(const Mat3& r) {
    const double up[3] = {0, 0, -calibration::kGravity_m_s2};  // specific force, NED
    board.set_specific_force_m_s2(to_body(r, up));
    board.set_field_gauss(to_body(r, field_));
    advance_us(10000);
    imu_.fetch((uint32_t)testbus::now_us());
    quad::ImuSample s;
    imu_.get(s);
    fresh_ = imu_.fresh();
    return s;
  }
  imu::Imu imu_;
  uint8_t fresh_ = 0;
  double field_[3] = {0.22, 0.02, 0.42};  // gauss, NED (mid-latitude)
};

// The six faces as rotations: +x down (nose down), -x down, +y down (right side), ...
Mat3 face_rotation(int face) {
  switch (face) {
    case 0: return rot_y(kPi / 2);   // nose straight down: body x along gravity
    case 1: return rot_y(-kPi / 2);  // nose straight up
    case 2: return rot_x(-kPi / 2);  // left side down: body y up
    case 3: return rot_x(kPi / 2);   // right side down
    case 4: return rot_x(kPi);       // upside down
    default: return rot_x(0);        // level
  }
}

TEST_F(Fits, SixPositionRecoversOffsetAndScaleOverNoiseSeeds) {
  const LinearErrors e = accel_errors();
  double worst_offset = 0, worst_scale = 0, worst_residual = 0;
  for (uint32_t seed = 1; seed <= 8; ++seed) {
    board.set_accel_errors(e);
    board.accel.set_noise_m_s2(0.05, seed);
    quad::Vec3f means[6], second[6];
    for (int k = 0; k < 6; ++k) {
      // The craft placed on each face, 3 deg off square (a real table and a real hand).
      const Mat3 r = mul(face_rotation(k), mul(rot_x(0.05 * ((seed + k) % 3 - 1.0)), rot_y(0.04)));
      calibration::StillWindow w;
      w.restart();
      calibration::StillWindow::Result res;
      int n = 0;
      do {  // the first window may still hold the sample of the previous face
        res = w.add(sample(r).accel_m_s2);
      } while (res != calibration::StillWindow::Result::kStill && ++n < 300);
      ASSERT_EQ(res, calibration::StillWindow::Result::kStill) << "face " << k << " span " << w.span();
      EXPECT_LT(n, 210) << "within two seconds after the craft was put down: face " << k << " seed " << seed;
      const int8_t face = calibration::face_of(w.mean());
      ASSERT_GE(face, 0) << k;
      means[face] = w.first_half_mean();
      second[face] = w.second_half_mean();
    }
    const calibration::AccelFit f = calibration::fit_six_position(means, second);
    ASSERT_TRUE(f.ok) << "seed " << seed << " residual " << f.residual_m_s2;
    // The model's offset and its scale (the matrix diagonal; the fit's scale undoes it).
    const float off[3] = {f.offset_m_s2.x, f.offset_m_s2.y, f.offset_m_s2.z};
    const float sc[3] = {f.scale.x, f.scale.y, f.scale.z};
    for (int i = 0; i < 3; ++i) {
      worst_offset = std::max(worst_offset, std::fabs(off[i] - e.offset[i]));
      worst_scale = std::max(worst_scale, std::fabs(sc[i] * e.matrix[i][i] - 1.0));
    }
    worst_residual = std::max(worst_residual, (double)f.residual_m_s2);
  }
  std::printf("six-position over 8 seeds: offset error <= %.4f m/s^2, scale error <= %.4f %%, residual <= %.4f m/s^2\n",
              worst_offset, 100 * worst_scale, worst_residual);
  EXPECT_LT(worst_offset, 0.02);  // 2 mg
  EXPECT_LT(worst_scale, 0.002);  // 0.2 %
  EXPECT_LT(worst_residual, 0.05);
}

TEST_F(Fits, SixPositionRefusesImplausibleFaces) {
  quad::Vec3f means[6] = {{9.8f, 0, 0}, {-9.8f, 0, 0}, {0, 9.8f, 0}, {0, -9.8f, 0}, {0, 0, 9.8f}, {0, 0, -9.8f}};
  EXPECT_TRUE(calibration::fit_six_position(means).ok);
  means[0].x = 15.0f;  // a face measured while pushed: 4 m/s^2 offset on x
  means[1].x = -7.0f;
  EXPECT_FALSE(calibration::fit_six_position(means).ok);
}

TEST_F(Fits, AStillWindowRefusesMotion) {
  board.accel.set_noise_m_s2(0.05, 3);
  calibration::StillWindow w;
  w.restart();
  calibration::StillWindow::Result res;
  int n = 0;
  do {
    // The craft rocked by hand: 4 deg at 1 Hz.
    res = w.add(sample(rot_x(0.07 * std::sin(2 * kPi * n++ / 100.0))).accel_m_s2);
  } while (res == calibration::StillWindow::Result::kCollecting);
  EXPECT_EQ(res, calibration::StillWindow::Result::kMoved) << w.span();
}

TEST_F(Fits, FacesAreRecognisedOnlyAlongAnAxis) {
  EXPECT_EQ(calibration::face_of({0, 0, -9.8f}), 5);
  EXPECT_EQ(calibration::face_of({9.7f, 0.5f, 0.3f}), 0);
  EXPECT_EQ(calibration::face_of({0, -9.8f, 0}), 3);
  EXPECT_EQ(calibration::face_of({6.9f, 0, 6.9f}), -1);  // on an edge
  EXPECT_EQ(calibration::face_of({0, 0, -3.0f}), -1);    // free fall
}

// A tumbling path through every attitude: three incommensurate rotations.
Mat3 tumble(double t) { return mul(rot_z(0.9 * t), mul(rot_y(0.37 * t + 0.3), rot_x(0.61 * t))); }

TEST_F(Fits, CompassRecoversHardAndSoftIronOverNoiseSeeds) {
  const LinearErrors e = mag_errors();
  double worst_hard = 0, worst_shape = 0, worst_residual = 0, worst_heading = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    board.set_mag_errors(e);
    board.mag.set_noise_gauss(0.003, seed);
    calibration::EllipsoidFit fit;
    fit.reset();
    for (int n = 0; n < 3000; ++n) {  // 60 s of turning at 50 Hz compass samples
      const quad::ImuSample s = sample(tumble(n * 0.01 + seed));
      if (fresh_ & quad::kSensorMag) fit.add(s.mag_gauss);
    }
    const uint8_t coverage = fit.coverage();
    const calibration::EllipsoidFit::Result r = fit.solve();
    ASSERT_TRUE(r.ok) << "seed " << seed << " residual " << r.residual << " coverage " << (int)coverage << " ratio "
                      << r.axis_ratio << " field " << r.field_gauss;
    const float h[3] = {r.hard_iron_gauss.x, r.hard_iron_gauss.y, r.hard_iron_gauss.z};
    for (int i = 0; i < 3; ++i) worst_hard = std::max(worst_hard, std::fabs(h[i] - e.offset[i]));
    // W M must be a multiple of the identity (no rotation, no stretch left).
    double wm[3][3] = {};
    const float* w = r.soft_iron;
    const double W[3][3] = {{w[0], w[1], w[2]}, {w[1], w[3], w[4]}, {w[2], w[4], w[5]}};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) wm[i][j] += W[i][k] * e.matrix[k][j];
    const double k = (wm[0][0] + wm[1][1] + wm[2][2]) / 3;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) worst_shape = std::max(worst_shape, std::fabs(wm[i][j] / k - (i == j ? 1 : 0)));
    worst_residual = std::max(worst_residual, (double)r.residual);
    // Heading through the corrected field at a few attitudes against the truth.
    calibration::Calibration cal = calibration::defaults(stick_mapping::Config(), 1000, 2000);
    cal.hard_iron_gauss = r.hard_iron_gauss;
    for (int i = 0; i < 6; ++i) cal.soft_iron[i] = r.soft_iron[i];
    calibration::Corrector corr;
    corr.configure(cal);
    for (int step = 0; step <= 12; ++step) {
      const double yaw = -3.0 + 0.5 * step;
      // The mean of 20 compass readings (0.003 G of noise is 0.8 deg on one reading).
      quad::ImuSample s;
      for (int n = 0; n < 4; ++n) s = sample(rot_z(yaw));  // the compass reads at 50 Hz
      quad::Vec3f sum = {0, 0, 0};
      int count = 0;
      for (int n = 0; n < 40; ++n) {
        s = sample(rot_z(yaw));
        if (!(fresh_ & quad::kSensorMag)) continue;
        sum = {sum.x + s.mag_gauss.x, sum.y + s.mag_gauss.y, sum.z + s.mag_gauss.z};
        ++count;
      }
      s.mag_gauss = {sum.x / count, sum.y / count, sum.z / count};
      corr.apply(s, 0x0F);
      const double heading = std::atan2(-s.mag_gauss.y, s.mag_gauss.x);  // level craft
      // Level, the heading from magnetic north is the yaw less the field's declination.
      const double d = std::remainder(heading - (yaw - std::atan2(field_[1], field_[0])), 2 * kPi);
      worst_heading = std::max(worst_heading, std::fabs(d));
    }
  }
  std::printf(
      "compass over 6 seeds: hard iron error <= %.4f G, soft iron shape error <= %.4f, residual <= %.4f, "
      "heading error <= %.3f deg\n",
      worst_hard, worst_shape, worst_residual, worst_heading * 180 / kPi);
  EXPECT_LT(worst_hard, 0.002);  // 2 mG, 0.4 % of the field
  EXPECT_LT(worst_shape, 0.005);
  EXPECT_LT(worst_residual, 0.02);
  EXPECT_LT(worst_heading * 180 / kPi, 1.0);
}

TEST_F(Fits, CompassRefusesAFlatTurnOnly) {
  board.set_mag_errors(mag_errors());
  board.mag.set_noise_gauss(0.003, 9);
  calibration::EllipsoidFit fit;
  fit.reset();
  for (int n = 0; n < 3000; ++n) {  // yawing on the ground, a little wobble
    const quad::ImuSample s = sample(mul(rot_z(n * 0.01), rot_x(0.05 * std::sin(n * 0.03))));
    if (fresh_ & quad::kSensorMag) fit.add(s.mag_gauss);
  }
  EXPECT_LT(fit.coverage(), calibration::kMinCoverageBins);
  EXPECT_FALSE(fit.solve().ok);
}

TEST_F(Fits, CompassRefusesAHemisphere) {
  board.set_mag_errors(mag_errors());
  calibration::EllipsoidFit fit;
  fit.reset();
  for (int n = 0; n < 3000; ++n) {  // never tipped more than 60 deg: one side of the sphere unseen
    const quad::ImuSample s = sample(mul(rot_z(n * 0.013), rot_x(1.0 * std::sin(n * 0.0071))));
    if (fresh_ & quad::kSensorMag) fit.add(s.mag_gauss);
  }
  const calibration::EllipsoidFit::Result r = fit.solve();
  EXPECT_FALSE(r.ok) << "coverage " << (int)fit.coverage() << " covered " << r.covered;
}

TEST(Eigen, SymmetricEigenReconstructsTheMatrix) {
  const float s[6] = {2.0f, 0.3f, -0.1f, 1.5f, 0.2f, 1.1f};
  float e[3], v[9];
  calibration::symmetric_eigen(s, e, v);
  const float full[3][3] = {{s[0], s[1], s[2]}, {s[1], s[3], s[4]}, {s[2], s[4], s[5]}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      float r = 0;
      for (int k = 0; k < 3; ++k) r += v[3 * i + k] * e[k] * v[3 * j + k];
      EXPECT_NEAR(r, full[i][j], 1e-5f);
    }
}

}  // namespace

// The fit a loop iteration at a time (one bounded step per call, quad-bench measures each) gives
// the one-shot arithmetic's result, and that is the least-squares ellipsoid a double-precision
// solve (Eigen) finds on the same samples, within float rounding of the sums.
TEST_F(Fits, CompassFitInStepsMatchesADoublePrecisionLeastSquaresFit) {
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    board.set_mag_errors(mag_errors());
    board.mag.set_noise_gauss(0.003, seed);
    calibration::EllipsoidFit fit;
    fit.reset();
    std::vector<Eigen::Vector3d> samples;
    for (int n = 0; n < 3000; ++n) {
      const quad::ImuSample s = sample(tumble(n * 0.01 + seed));
      if (!(fresh_ & quad::kSensorMag)) continue;
      fit.add(s.mag_gauss);
      samples.emplace_back(s.mag_gauss.x, s.mag_gauss.y, s.mag_gauss.z);
    }
    calibration::EllipsoidFit copy = fit;
    const calibration::EllipsoidFit::Result once = copy.solve();
    EXPECT_FALSE(fit.solving());
    fit.begin_solve();
    calibration::EllipsoidFit::Result r;
    int steps = 1;
    while (!fit.solve_step(r)) {
      ASSERT_TRUE(fit.solving());
      ASSERT_LT(++steps, calibration::EllipsoidFit::kMaxSolveSteps + 1);
    }
    EXPECT_FALSE(fit.solving());
    EXPECT_GE(steps, 16) << "nine Cholesky rows, the solves, at least one Jacobi sweep, the end";
    EXPECT_EQ(0, std::memcmp(&once, &r, sizeof r)) << "the same arithmetic as in one call";
    ASSERT_TRUE(r.ok);

    // The reference: x'Ax + 2v'x = 1 by least squares in double, in the fit's scaled units.
    const double k = calibration::EllipsoidFit::kScale_gauss;
    Eigen::MatrixXd d((Eigen::Index)samples.size(), 9);
    for (size_t i = 0; i < samples.size(); ++i) {
      const Eigen::Vector3d x = samples[i] / k;
      d.row((Eigen::Index)i) << x(0) * x(0), x(1) * x(1), x(2) * x(2), 2 * x(0) * x(1), 2 * x(0) * x(2),
          2 * x(1) * x(2), 2 * x(0), 2 * x(1), 2 * x(2);
    }
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(d.rows());
    const Eigen::VectorXd p = d.colPivHouseholderQr().solve(ones);
    Eigen::Matrix3d a;
    a << p(0), p(3), p(4), p(3), p(1), p(5), p(4), p(5), p(2);
    const Eigen::Vector3d c = -a.inverse() * p.segment<3>(6);
    const double sc = 1 + c.dot(a * c);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(a / sc);
    const Eigen::Matrix3d w0 =
        es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
    const double radius = 1 / std::cbrt(w0.determinant());
    const Eigen::Matrix3d w = w0 * radius;
    const double residual = std::sqrt((d * p - ones).squaredNorm() / (double)d.rows()) / (2 * sc);
    const float* got = r.soft_iron;
    const double want[6] = {w(0, 0), w(0, 1), w(0, 2), w(1, 1), w(1, 2), w(2, 2)};
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(got[i], want[i], 2e-4) << "soft iron " << i;
    EXPECT_NEAR(r.hard_iron_gauss.x, c(0) * k, 2e-5);
    EXPECT_NEAR(r.hard_iron_gauss.y, c(1) * k, 2e-5);
    EXPECT_NEAR(r.hard_iron_gauss.z, c(2) * k, 2e-5);
    EXPECT_NEAR(r.field_gauss, radius * k, 2e-5);
    EXPECT_NEAR(r.residual, residual, 0.1 * residual) << "the residual is a difference of large sums in float";
    std::printf("seed %u: %d steps; float vs double: hard iron %.2g G, soft iron %.2g, residual %.4f vs %.4f\n", seed,
                steps,
                std::max({std::fabs(r.hard_iron_gauss.x - c(0) * k), std::fabs(r.hard_iron_gauss.y - c(1) * k),
                          std::fabs(r.hard_iron_gauss.z - c(2) * k)}),
                std::fabs(got[0] - want[0]) + std::fabs(got[1] - want[1]) + std::fabs(got[3] - want[3]),
                (double)r.residual, residual);
  }
}

// Too few samples, or an ellipsoid that is no ellipsoid: the steps end at once with a refusal.
TEST_F(Fits, CompassFitInStepsEndsOnBadData) {
  calibration::EllipsoidFit fit;
  fit.reset();
  for (int i = 0; i < 5; ++i) fit.add({0.1f * i, 0, 0});
  fit.begin_solve();
  calibration::EllipsoidFit::Result r;
  EXPECT_TRUE(fit.solve_step(r));
  EXPECT_FALSE(r.ok);
  fit.reset();
  for (int i = 0; i < 200; ++i) fit.add({0.3f, 0.01f * (float)(i % 7), 0.2f});  // a line: singular sums
  fit.begin_solve();
  int steps = 1;
  while (!fit.solve_step(r)) ++steps;
  EXPECT_FALSE(r.ok);
  EXPECT_LE(steps, 9) << "the factorisation stops at the first non-positive pivot";
}
