// SPDX-License-Identifier: BSD-3-Clause
// The fits: still windows, faces, the six-position sphere fit, the compass ellipsoid.
#include <math.h>
#include <string.h>

#include "calibration.h"

namespace calibration {
namespace {

float get(const quad::Vec3f& v, uint8_t i) { return i == 0 ? v.x : i == 1 ? v.y : v.z; }
void set(quad::Vec3f& v, uint8_t i, float x) {
  if (i == 0) v.x = x;
  else if (i == 1) v.y = x;
  else v.z = x;
}
float norm(const quad::Vec3f& v) { return sqrtf(v.x * v.x + v.y * v.y + v.z * v.z); }

// Index of (i, j), i <= j, in a row-major upper triangle of an n x n matrix.
constexpr uint8_t upper(uint8_t i, uint8_t j, uint8_t n) { return (uint8_t)(i * n - i * (i - 1) / 2 + (j - i)); }

// Cholesky of a symmetric positive definite a (upper triangle, n <= 9) in place, one row at a
// time (a becomes L' in the same layout; inv[i] = 1 / L_ii: a multiply where a division costs
// ~4 times as much on the AVR). False when a is not positive definite.
bool cholesky_row(float* a, float* inv, uint8_t i, uint8_t n) {
  for (uint8_t j = i; j < n; ++j) {
    float s = a[upper(i, j, n)];
    for (uint8_t k = 0; k < i; ++k) s -= a[upper(k, i, n)] * a[upper(k, j, n)];
    if (i == j) {
      if (!(s > 0.0f)) return false;
      const float l = sqrtf(s);
      a[upper(i, i, n)] = l;
      inv[i] = 1.0f / l;
    } else {
      a[upper(i, j, n)] = s * inv[i];
    }
  }
  return true;
}
// After the factorisation: L y = b (L = a' here) in place.
void forward_solve(const float* a, const float* inv, float* b, uint8_t n) {
  for (uint8_t i = 0; i < n; ++i) {
    float s = b[i];
    for (uint8_t k = 0; k < i; ++k) s -= a[upper(k, i, n)] * b[k];
    b[i] = s * inv[i];
  }
}
// Then L' x = y in place.
void back_solve(const float* a, const float* inv, float* b, uint8_t n) {
  for (int8_t i = (int8_t)(n - 1); i >= 0; --i) {
    float s = b[i];
    for (uint8_t k = (uint8_t)(i + 1); k < n; ++k) s -= a[upper((uint8_t)i, k, n)] * b[k];
    b[i] = s * inv[i];
  }
}
// Solves a x = b for a symmetric positive definite a in place (b becomes x). The six-position
// fit's (6 x 6: ~52k cycles with its quality, once); the compass steps through the same parts.
bool cholesky_solve(float* a, float* b, uint8_t n) {
  float inv[9];
  for (uint8_t i = 0; i < n; ++i) {
    if (!cholesky_row(a, inv, i, n)) return false;
  }
  forward_solve(a, inv, b, n);
  back_solve(a, inv, b, n);
  return true;
}

// One Jacobi rotation of symmetric a zeroing a[p][q], accumulated into the eigenvectors v
// (columns, row-major), with the symmetric update (Numerical Recipes' jacobi): it touches the two
// diagonal entries and the other row's pair, not the whole matrix. False when a[p][q] was
// already negligible at float precision (no rotation).
bool jacobi_rotate(float a[3][3], float v[9], uint8_t p, uint8_t q) {
  const float apq = a[p][q];
  if (fabsf(apq) <= 1e-7f * (fabsf(a[p][p]) + fabsf(a[q][q]))) return false;
  const float theta = (a[q][q] - a[p][p]) / (2.0f * apq);
  const float t = (theta >= 0 ? 1.0f : -1.0f) / (fabsf(theta) + sqrtf(theta * theta + 1.0f));
  const float c = 1.0f / sqrtf(t * t + 1.0f), sn = t * c;
  a[p][p] -= t * apq;
  a[q][q] += t * apq;
  a[p][q] = a[q][p] = 0.0f;
  const uint8_t r = (uint8_t)(3 - p - q);
  const float arp = a[r][p], arq = a[r][q];
  a[r][p] = a[p][r] = c * arp - sn * arq;
  a[r][q] = a[q][r] = sn * arp + c * arq;
  for (uint8_t k = 0; k < 3; ++k) {
    const float vkp = v[3 * k + p], vkq = v[3 * k + q];
    v[3 * k + p] = c * vkp - sn * vkq;
    v[3 * k + q] = sn * vkp + c * vkq;
  }
  return true;
}
constexpr uint8_t kJacobiSweeps = 8;
// The pairs of a cyclic sweep: (0, 1), (0, 2), (1, 2).
uint8_t pair_p(uint8_t k) { return k < 2 ? 0 : 1; }
uint8_t pair_q(uint8_t k) { return k == 0 ? 1 : 2; }

// Adds one row to normal equations kept as an upper triangle (row-major) and a right-hand side
// of ones: the triangle's order is the loops' order, so no index arithmetic.
void accumulate(float* ata, float* atb, const float* row, uint8_t n) {
  float* a = ata;
  for (uint8_t i = 0; i < n; ++i) {
    const float ri = row[i];
    atb[i] += ri;
    for (uint8_t j = i; j < n; ++j) *a++ += ri * row[j];
  }
}

// 3x3 symmetric (xx, xy, xz, yy, yz, zz) element (i, j).
float sym(const float s[6], uint8_t i, uint8_t j) {
  if (i > j) {
    const uint8_t t = i;
    i = j;
    j = t;
  }
  return s[upper(i, j, 3)];
}

// The 26 cube directions: each component of the unit vector as -1, 0, +1 (beyond sin 22.5 deg).
uint8_t bin_of(const quad::Vec3f& d) {
  const float n = norm(d);
  if (!(n > 0.0f)) return 0xFF;
  const float t = 0.3827f * n;
  uint8_t code = 0;
  for (uint8_t i = 0; i < 3; ++i) {
    const float c = get(d, i);
    code = (uint8_t)(code * 3 + (c > t ? 2 : c < -t ? 0 : 1));
  }
  return code == 13 ? 0xFF : code;  // 13: all zero, cannot happen for a unit vector
}

}  // namespace

// ---- still windows and faces ----------------------------------------------------------------
StillWindow::Result StillWindow::add(const quad::Vec3f& v) {
  if (n_ == 0) {
    sum_ = {0, 0, 0};
    min_ = max_ = v;
  }
  if (n_ == kStillSamples / 2) half_sum_ = sum_;
  sum_.x += v.x;
  sum_.y += v.y;
  sum_.z += v.z;
  span_ = 0;
  for (uint8_t i = 0; i < 3; ++i) {
    const float x = get(v, i);
    if (x < get(min_, i)) set(min_, i, x);
    if (x > get(max_, i)) set(max_, i, x);
    const float s = get(max_, i) - get(min_, i);
    if (s > span_) span_ = s;
  }
  // Moved: say so at once and start the next window with the next sample, so a window begins
  // as soon as the craft is put down rather than at a fixed cadence.
  if (span_ > kMaxStillSpan_m_s2) {
    n_ = 0;
    return Result::kMoved;
  }
  if (++n_ < kStillSamples) return Result::kCollecting;
  n_ = 0;
  return Result::kStill;
}

quad::Vec3f StillWindow::mean() const {
  const float k = 1.0f / kStillSamples;
  return {sum_.x * k, sum_.y * k, sum_.z * k};
}
// The halves of the window in whole samples (the first half is the smaller when odd).
constexpr uint8_t kFirstHalfSamples = kStillSamples / 2;
constexpr uint8_t kSecondHalfSamples = kStillSamples - kFirstHalfSamples;
quad::Vec3f StillWindow::first_half_mean() const {
  const float k = 1.0f / kFirstHalfSamples;
  return {half_sum_.x * k, half_sum_.y * k, half_sum_.z * k};
}
quad::Vec3f StillWindow::second_half_mean() const {
  const float k = 1.0f / kSecondHalfSamples;
  return {(sum_.x - half_sum_.x) * k, (sum_.y - half_sum_.y) * k, (sum_.z - half_sum_.z) * k};
}

int8_t face_of(const quad::Vec3f& m) {
  const float n = norm(m);
  if (fabsf(n - kGravity_m_s2) > 0.25f * kGravity_m_s2) return -1;
  for (uint8_t i = 0; i < 3; ++i) {
    const float c = get(m, i);
    if (fabsf(c) >= 0.9063f * n) return (int8_t)(2 * i + (c > 0 ? 0 : 1));  // cos 25 deg
  }
  return -1;
}

// ---- six-position sphere fit ---------------------------------------------------------------
void SixPositionFit::reset() {
  memset(ata_, 0, sizeof ata_);
  memset(atb_, 0, sizeof atb_);
}

void SixPositionFit::add(const quad::Vec3f& m) {
  const float k = 1.0f / kGravity_m_s2;
  const float x = m.x * k, y = m.y * k, z = m.z * k;
  const float row[6] = {x * x, y * y, z * z, 2 * x, 2 * y, 2 * z};
  accumulate(ata_, atb_, row, 6);
}

AccelFit SixPositionFit::solve(const quad::Vec3f* points, uint8_t n) {
  AccelFit f;
  f.ok = false;
  float* b = atb_;
  if (!cholesky_solve(ata_, b, 6)) return f;
  float r2 = 1.0f;
  for (uint8_t i = 0; i < 3; ++i) {
    if (!(b[i] > 0.0f)) return f;
    r2 += b[3 + i] * b[3 + i] / b[i];
  }
  if (!(r2 > 0.0f)) return f;
  float p[6];
  for (uint8_t i = 0; i < 3; ++i) {
    p[i] = -b[3 + i] / b[i] * kGravity_m_s2;
    p[3 + i] = sqrtf(b[i] / r2);
  }
  float ss = 0;
  for (uint8_t k = 0; k < n; ++k) {
    quad::Vec3f c;
    for (uint8_t i = 0; i < 3; ++i) set(c, i, p[3 + i] * (get(points[k], i) - p[i]));
    const float e = norm(c) - kGravity_m_s2;
    ss += e * e;
  }
  f.offset_m_s2 = {p[0], p[1], p[2]};
  f.scale = {p[3], p[4], p[5]};
  f.residual_m_s2 = n ? sqrtf(ss / n) : 0.0f;
  f.ok = true;
  for (uint8_t i = 0; i < 3; ++i) {
    if (!(fabsf(p[i]) <= kMaxAccelOffset_m_s2) || !(p[3 + i] >= kMinAccelScale && p[3 + i] <= kMaxAccelScale))
      f.ok = false;
  }
  if (!(f.residual_m_s2 <= kMaxSixPositionResidual_m_s2)) f.ok = false;
  return f;
}

AccelFit fit_six_position(const quad::Vec3f means[6], const quad::Vec3f* more) {
  SixPositionFit fit;
  fit.reset();
  for (uint8_t k = 0; k < 6; ++k) fit.add(means[k]);
  if (more) {
    for (uint8_t k = 0; k < 6; ++k) fit.add(more[k]);
  }
  AccelFit f = fit.solve(means, 6);
  if (more) {  // the quality over all twelve
    float ss = 6 * f.residual_m_s2 * f.residual_m_s2;
    for (uint8_t k = 0; k < 6; ++k) {
      const quad::Vec3f c = {f.scale.x * (more[k].x - f.offset_m_s2.x), f.scale.y * (more[k].y - f.offset_m_s2.y),
                             f.scale.z * (more[k].z - f.offset_m_s2.z)};
      const float e = norm(c) - kGravity_m_s2;
      ss += e * e;
    }
    f.residual_m_s2 = sqrtf(ss / 12);
    if (!(f.residual_m_s2 <= kMaxSixPositionResidual_m_s2)) f.ok = false;
  }
  return f;
}

// ---- symmetric eigen decomposition ---------------------------------------------------------
void symmetric_eigen(const float s[6], float e[3], float v[9]) {
  float a[3][3];
  for (uint8_t i = 0; i < 3; ++i) {
    for (uint8_t j = 0; j < 3; ++j) {
      a[i][j] = sym(s, i, j);
      v[3 * i + j] = i == j ? 1.0f : 0.0f;
    }
  }
  for (uint8_t sweep = 0; sweep < kJacobiSweeps; ++sweep) {
    bool rotated = false;
    for (uint8_t k = 0; k < 3; ++k) rotated = jacobi_rotate(a, v, pair_p(k), pair_q(k)) || rotated;
    if (!rotated) break;
  }
  for (uint8_t i = 0; i < 3; ++i) e[i] = a[i][i];
}

// ---- compass ellipsoid ----------------------------------------------------------------------
void EllipsoidFit::reset() {
  memset(&sums_, 0, sizeof sums_);
  min_ = max_ = {0, 0, 0};  // set by the first sample
  bins_ = 0;
  n_ = 0;
  step_ = kNotSolving;
}

void EllipsoidFit::add(const quad::Vec3f& m) {
  const float k = 1.0f / kScale_gauss;
  const float x = m.x * k, y = m.y * k, z = m.z * k;
  const float row[9] = {x * x, y * y, z * z, 2 * x * y, 2 * x * z, 2 * y * z, 2 * x, 2 * y, 2 * z};
  accumulate(sums_.ata, sums_.atb, row, 9);
  if (n_ == 0) min_ = max_ = m;
  if (n_ < 0xFFFF) ++n_;
  for (uint8_t i = 0; i < 3; ++i) {
    const float c = get(m, i);
    if (c < get(min_, i)) set(min_, i, c);
    if (c > get(max_, i)) set(max_, i, c);
  }
  // Direction from the running centre (the middle of the ranges seen so far).
  const quad::Vec3f d = {m.x - 0.5f * (min_.x + max_.x), m.y - 0.5f * (min_.y + max_.y),
                         m.z - 0.5f * (min_.z + max_.z)};
  const uint8_t b = bin_of(d);
  if (b != 0xFF) bins_ |= 1ul << (b > 13 ? b - 1 : b);
}

uint8_t EllipsoidFit::coverage() const {
  uint8_t n = 0;
  for (uint32_t b = bins_; b; b &= b - 1) ++n;
  return n;
}

EllipsoidFit::Result EllipsoidFit::solve() {
  begin_solve();
  Result r;
  while (!solve_step(r)) {
  }
  return r;
}

void EllipsoidFit::begin_solve() {
  memcpy(p_, sums_.atb, sizeof p_);
  step_ = 0;
  rotation_ = 0;
  rotated_ = false;
}

// The steps (quad-bench calibration.ellipsoid_step_*): the nine rows of the 9 x 9 Cholesky, the
// two triangular solves, the residual's sums, the eigenvectors of A one Jacobi rotation at a time
// (at most 8 sweeps of 3), the centre, and the soft iron with the checks.
namespace {
constexpr uint8_t kStepForward = 9, kStepBack = 10, kStepResidual = 11, kStepResidualEnd = 12, kStepEigenStart = 13,
                  kStepRotate = 14, kStepCentre = 15;
}  // namespace

bool EllipsoidFit::solve_step(Result& r) {
  const uint8_t step = step_;
  if (step == kNotSolving || n_ < 10) return fail(r);
  if (step < kStepForward) {
    if (!cholesky_row(sums_.ata, inv_, step, 9)) return fail(r);
  } else if (step == kStepForward) {
    forward_solve(sums_.ata, inv_, p_, 9);
  } else if (step == kStepBack) {
    back_solve(sums_.ata, inv_, p_, 9);
  } else if (step == kStepResidual || step == kStepResidualEnd) {
    // The residual needs b'p and p'(D'D)p; the latter is |L'p|^2 after the factorisation. In two
    // steps (rows 0..2 have 24 of the 45 products); the partial sums wait in inv_, free now.
    float& ptb = inv_[0];
    float& ptap = inv_[1];
    const uint8_t first = step == kStepResidual ? 0 : 3, end = step == kStepResidual ? 3 : 9;
    if (first == 0) ptb = ptap = 0;
    for (uint8_t i = first; i < end; ++i) {
      ptb += p_[i] * sums_.atb[i];
      float lp = 0;
      for (uint8_t j = i; j < 9; ++j) lp += sums_.ata[upper(i, j, 9)] * p_[j];
      ptap += lp * lp;
    }
    if (end == 9) eig_.ssr = ptap - 2.0f * ptb + (float)n_;  // the sums are not needed from here on
  } else if (step == kStepEigenStart) {
    // Quadric x'Ax + 2v'x = 1 (scaled units): A's eigenvectors first.
    const float a6[6] = {p_[0], p_[3], p_[4], p_[1], p_[5], p_[2]};
    for (uint8_t i = 0; i < 3; ++i) {
      for (uint8_t j = 0; j < 3; ++j) {
        eig_.a[i][j] = sym(a6, i, j);
        eig_.v[3 * i + j] = i == j ? 1.0f : 0.0f;
      }
    }
  } else if (step == kStepRotate) {
    const uint8_t k = (uint8_t)(rotation_ % 3);
    if (jacobi_rotate(eig_.a, eig_.v, pair_p(k), pair_q(k))) rotated_ = true;
    ++rotation_;
    // A sweep without a rotation, or the last sweep: done; else the next rotation.
    const bool sweep_end = k == 2;
    if (!sweep_end || (rotated_ && rotation_ < 3 * kJacobiSweeps)) {
      if (sweep_end) rotated_ = false;
      return false;
    }
  } else if (step < kStepCentre + 3) {
    // Centre c = -A^-1 v, a row a step; A^-1 = V diag(1/e) V'.
    const uint8_t i = (uint8_t)(step - kStepCentre);
    float* ie = eig_.ie;
    if (i == 0) {
      for (uint8_t k = 0; k < 3; ++k) {
        if (!(eig_.a[k][k] > 0)) return fail(r);
        ie[k] = 1.0f / eig_.a[k][k];
      }
    }
    const float* v = eig_.v;
    const float* vv = p_ + 6;
    float ci = 0;
    for (uint8_t j = 0; j < 3; ++j) {
      float inv = 0;
      for (uint8_t k = 0; k < 3; ++k) inv += v[3 * i + k] * v[3 * j + k] * ie[k];
      ci -= inv * vv[j];
    }
    eig_.c[i] = ci;
  } else if (step == kStepCentre + 3) {
    // (x-c)'A(x-c) = 1 + c'Ac = s.
    const float a6[6] = {p_[0], p_[3], p_[4], p_[1], p_[5], p_[2]};
    const float* c = eig_.c;
    float cac = 0;
    for (uint8_t i = 0; i < 3; ++i) {
      for (uint8_t j = 0; j < 3; ++j) cac += c[i] * sym(a6, i, j) * c[j];
    }
    eig_.s = 1.0f + cac;
    if (!(eig_.s > 0)) return fail(r);
  } else if (step == kStepCentre + 4) {
    scale();
  } else if (step == kStepCentre + 5) {
    soft_iron();
  } else {
    finish(r);
    step_ = kNotSolving;
    return true;
  }
  ++step_;
  return false;
}

bool EllipsoidFit::fail(Result& r) {
  memset(&r, 0, sizeof r);
  step_ = kNotSolving;
  return true;
}

// W0 = sqrt(A / s) maps the ellipsoid onto the unit sphere; W = W0 / det(W0)^(1/3) keeps the
// volume, so the corrected field has the ellipsoid's mean radius 1 / det(W0)^(1/3).
void EllipsoidFit::scale() {
  Result& r = eig_.result;
  memset(&r, 0, sizeof r);
  const float s = eig_.s;
  float emin = 1e30f, emax = 0;
  float det = 1;
  for (uint8_t k = 0; k < 3; ++k) {
    const float e = eig_.a[k][k];
    eig_.root[k] = sqrtf(e / s);
    det *= eig_.root[k];
    if (e < emin) emin = e;
    if (e > emax) emax = e;
  }
  eig_.radius = 1.0f / cbrtf(det);  // scaled units
  const float* c = eig_.c;
  r.hard_iron_gauss = {c[0] * kScale_gauss, c[1] * kScale_gauss, c[2] * kScale_gauss};
  r.field_gauss = eig_.radius * kScale_gauss;
  r.axis_ratio = sqrtf(emax / emin);
  // The algebraic error of a sample is s (|W0 (x - c)|^2 - 1) ~ 2 s dr / r.
  const float ssr = eig_.ssr;
  r.residual = sqrtf((ssr > 0 ? ssr : 0) / (float)n_) / (2.0f * s);
}

void EllipsoidFit::soft_iron() {
  const float* v = eig_.v;
  for (uint8_t i = 0; i < 3; ++i) {
    for (uint8_t j = i; j < 3; ++j) {
      float w = 0;
      for (uint8_t k = 0; k < 3; ++k) w += v[3 * i + k] * eig_.root[k] * v[3 * j + k];
      eig_.result.soft_iron[upper(i, j, 3)] = w * eig_.radius;
    }
  }
}

void EllipsoidFit::finish(Result& out) {
  Result& r = eig_.result;
  const float* v = eig_.v;
  r.covered = true;
  for (uint8_t i = 0; i < 3; ++i) {
    // The ellipsoid's half-extent along raw axis i: sqrt(s (A^-1)_ii), in gauss.
    float inv = 0;
    for (uint8_t k = 0; k < 3; ++k) inv += v[3 * i + k] * v[3 * i + k] * eig_.ie[k];
    const float half = sqrtf(eig_.s * inv) * kScale_gauss;
    if (get(max_, i) - get(min_, i) < 1.5f * half) r.covered = false;
  }
  r.ok = r.covered && coverage() >= kMinCoverageBins && n_ >= kMinCompassSamples && r.residual <= kMaxCompassResidual &&
         r.axis_ratio <= kMaxSoftIronRatio && r.field_gauss >= kMinField_gauss && r.field_gauss <= kMaxField_gauss;
  out = r;
}

}  // namespace calibration
