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

// Solves a x = b for a symmetric positive definite a (upper triangle, n <= 9) in place by
// Cholesky (a becomes L' in the same layout). False when a is not positive definite.
bool cholesky_solve(float* a, float* b, uint8_t n) {
  float inv[9];  // 1 / L_ii: a multiply where a division costs ~4 times as much on the AVR
  for (uint8_t i = 0; i < n; ++i) {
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
  }
  // L y = b (L = a' here), then L' x = y.
  for (uint8_t i = 0; i < n; ++i) {
    float s = b[i];
    for (uint8_t k = 0; k < i; ++k) s -= a[upper(k, i, n)] * b[k];
    b[i] = s * inv[i];
  }
  for (int8_t i = (int8_t)(n - 1); i >= 0; --i) {
    float s = b[i];
    for (uint8_t k = (uint8_t)(i + 1); k < n; ++k) s -= a[upper((uint8_t)i, k, n)] * b[k];
    b[i] = s * inv[i];
  }
  return true;
}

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
  // Cyclic Jacobi with the symmetric update (Numerical Recipes' jacobi): a rotation touches the
  // two diagonal entries and the other row's pair, not the whole matrix (half the cycles).
  for (uint8_t sweep = 0; sweep < 8; ++sweep) {
    bool rotated = false;
    for (uint8_t p = 0; p < 2; ++p) {
      for (uint8_t q = (uint8_t)(p + 1); q < 3; ++q) {
        const float apq = a[p][q];
        // Off-diagonal already negligible at float precision: no rotation.
        if (fabsf(apq) <= 1e-7f * (fabsf(a[p][p]) + fabsf(a[q][q]))) continue;
        rotated = true;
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
      }
    }
    if (!rotated) break;
  }
  for (uint8_t i = 0; i < 3; ++i) e[i] = a[i][i];
}

// ---- compass ellipsoid ----------------------------------------------------------------------
void EllipsoidFit::reset() {
  memset(ata_, 0, sizeof ata_);
  memset(atb_, 0, sizeof atb_);
  min_ = max_ = {0, 0, 0};  // set by the first sample
  bins_ = 0;
  n_ = 0;
}

void EllipsoidFit::add(const quad::Vec3f& m) {
  const float k = 1.0f / kScale_gauss;
  const float x = m.x * k, y = m.y * k, z = m.z * k;
  const float row[9] = {x * x, y * y, z * z, 2 * x * y, 2 * x * z, 2 * y * z, 2 * x, 2 * y, 2 * z};
  accumulate(ata_, atb_, row, 9);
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
  Result r;
  memset(&r, 0, sizeof r);
  if (n_ < 10) return r;
  float p[9];
  memcpy(p, atb_, sizeof p);
  // The residual needs b'p and p'(D'D)p; the latter is |L'p|^2 after the factorisation.
  if (!cholesky_solve(ata_, p, 9)) return r;
  float ptb = 0, ptap = 0;
  for (uint8_t i = 0; i < 9; ++i) {
    ptb += p[i] * atb_[i];
    float lp = 0;
    for (uint8_t j = i; j < 9; ++j) lp += ata_[upper(i, j, 9)] * p[j];
    ptap += lp * lp;
  }
  const float ssr = ptap - 2.0f * ptb + (float)n_;
  // Quadric x'Ax + 2v'x = 1 (scaled units): centre c = -A^-1 v, (x-c)'A(x-c) = 1 + c'Ac = s.
  const float a6[6] = {p[0], p[3], p[4], p[1], p[5], p[2]};
  float e[3], v[9];
  symmetric_eigen(a6, e, v);
  if (!(e[0] > 0 && e[1] > 0 && e[2] > 0)) return r;
  // A^-1 = V diag(1/e) V'.
  const float vv[3] = {p[6], p[7], p[8]};
  const float ie[3] = {1.0f / e[0], 1.0f / e[1], 1.0f / e[2]};
  float c[3] = {0, 0, 0};
  for (uint8_t i = 0; i < 3; ++i) {
    for (uint8_t j = 0; j < 3; ++j) {
      float inv = 0;
      for (uint8_t k = 0; k < 3; ++k) inv += v[3 * i + k] * v[3 * j + k] * ie[k];
      c[i] -= inv * vv[j];
    }
  }
  float cac = 0;
  for (uint8_t i = 0; i < 3; ++i) {
    for (uint8_t j = 0; j < 3; ++j) cac += c[i] * sym(a6, i, j) * c[j];
  }
  const float s = 1.0f + cac;
  if (!(s > 0)) return r;
  // W0 = sqrt(A / s) maps the ellipsoid onto the unit sphere; W = W0 / det(W0)^(1/3) keeps the
  // volume, so the corrected field has the ellipsoid's mean radius 1 / det(W0)^(1/3).
  float root[3], emin = 1e30f, emax = 0;
  float det = 1;
  for (uint8_t k = 0; k < 3; ++k) {
    root[k] = sqrtf(e[k] / s);
    det *= root[k];
    if (e[k] < emin) emin = e[k];
    if (e[k] > emax) emax = e[k];
  }
  const float radius = 1.0f / cbrtf(det);  // scaled units
  for (uint8_t i = 0; i < 3; ++i) {
    for (uint8_t j = i; j < 3; ++j) {
      float w = 0;
      for (uint8_t k = 0; k < 3; ++k) w += v[3 * i + k] * root[k] * v[3 * j + k];
      r.soft_iron[upper(i, j, 3)] = w * radius;
    }
  }
  r.hard_iron_gauss = {c[0] * kScale_gauss, c[1] * kScale_gauss, c[2] * kScale_gauss};
  r.field_gauss = radius * kScale_gauss;
  r.axis_ratio = sqrtf(emax / emin);
  // The algebraic error of a sample is s (|W0 (x - c)|^2 - 1) ~ 2 s dr / r.
  r.residual = sqrtf((ssr > 0 ? ssr : 0) / (float)n_) / (2.0f * s);
  r.covered = true;
  for (uint8_t i = 0; i < 3; ++i) {
    // The ellipsoid's half-extent along raw axis i: sqrt(s (A^-1)_ii), in gauss.
    float inv = 0;
    for (uint8_t k = 0; k < 3; ++k) inv += v[3 * i + k] * v[3 * i + k] * ie[k];
    const float half = sqrtf(s * inv) * kScale_gauss;
    if (get(max_, i) - get(min_, i) < 1.5f * half) r.covered = false;
  }
  r.ok = r.covered && coverage() >= kMinCoverageBins && n_ >= kMinCompassSamples && r.residual <= kMaxCompassResidual &&
         r.axis_ratio <= kMaxSoftIronRatio && r.field_gauss >= kMinField_gauss && r.field_gauss <= kMaxField_gauss;
  return r;
}

}  // namespace calibration
