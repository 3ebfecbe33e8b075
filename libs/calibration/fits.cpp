// The fits: still windows, faces, the six-position sphere fit, the compass ellipsoid.
#include <math.h>
#include <string.h>

#include "calibration.h"

namespace calibration {
namespace {

float get(const quad::Vec3f& v, uint8_t i) { return i == 0 ? v.x : i == 1 ? v.y : v.z; }
void set(quad::Vec3f& v, uint8_t i, float x) {
  if (i == 0) v.x = x; else if (i == 1) v.y = x; else v.z = x;
}
float norm(const quad::Vec3f& v) { return sqrtf(v.x * v.x + v.y * v.y + v.z * v.z); }

// Index of (i, j), i <= j, in a row-major upper triangle of an n x n matrix.
constexpr uint8_t upper(uint8_t i, uint8_t j, uint8_t n) { return (uint8_t)(i * n - i * (i - 1) / 2 + (j - i)); }

// Solves a x = b for a symmetric positive definite a (upper triangle, n <= 9) in place by
// Cholesky (a becomes L' in the same layout). False when a is not positive definite.
bool cholesky_solve(float* a, float* b, uint8_t n) {
  for (uint8_t i = 0; i < n; ++i) {
    for (uint8_t j = i; j < n; ++j) {
      float s = a[upper(i, j, n)];
      for (uint8_t k = 0; k < i; ++k) s -= a[upper(k, i, n)] * a[upper(k, j, n)];
      if (i == j) {
        if (!(s > 0.0f)) return false;
        a[upper(i, i, n)] = sqrtf(s);
      } else {
        a[upper(i, j, n)] = s / a[upper(i, i, n)];
      }
    }
  }
  // L y = b (L = a' here), then L' x = y.
  for (uint8_t i = 0; i < n; ++i) {
    float s = b[i];
    for (uint8_t k = 0; k < i; ++k) s -= a[upper(k, i, n)] * b[k];
    b[i] = s / a[upper(i, i, n)];
  }
  for (int8_t i = (int8_t)(n - 1); i >= 0; --i) {
    float s = b[i];
    for (uint8_t k = (uint8_t)(i + 1); k < n; ++k) s -= a[upper((uint8_t)i, k, n)] * b[k];
    b[i] = s / a[upper((uint8_t)i, (uint8_t)i, n)];
  }
  return true;
}

// 3x3 symmetric (xx, xy, xz, yy, yz, zz) element (i, j).
float sym(const float s[6], uint8_t i, uint8_t j) {
  if (i > j) { const uint8_t t = i; i = j; j = t; }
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
  sum_.x += v.x; sum_.y += v.y; sum_.z += v.z;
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
quad::Vec3f StillWindow::first_half_mean() const {
  const float k = 1.0f / (kStillSamples / 2);
  return {half_sum_.x * k, half_sum_.y * k, half_sum_.z * k};
}
quad::Vec3f StillWindow::second_half_mean() const {
  const float k = 1.0f / (kStillSamples - kStillSamples / 2);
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
AccelFit fit_six_position(const quad::Vec3f means[6], const quad::Vec3f* more) {
  const uint8_t points = more ? 12 : 6;
  AccelFit f;
  f.ok = false;
  // Closed form per axis from the two faces along it, as the start.
  float p[6];  // offset x y z, scale x y z
  for (uint8_t i = 0; i < 3; ++i) {
    const float plus = get(means[2 * i], i), minus = get(means[2 * i + 1], i);
    p[i] = 0.5f * (plus + minus);
    const float half = 0.5f * (plus - minus);
    p[3 + i] = half > 0.1f ? kGravity_m_s2 / half : 1.0f;
  }
  // Gauss-Newton on r_k = |s (m_k - o)|^2 / g^2 - 1: six faces, six unknowns.
  for (uint8_t iter = 0; iter < 8; ++iter) {
    float jtj[21] = {0};
    float jtr[6] = {0};
    for (uint8_t k = 0; k < points; ++k) {
      const quad::Vec3f& m = k < 6 ? means[k] : more[k - 6];
      float d[3], u[3], row[6];
      float r = -1.0f;
      for (uint8_t i = 0; i < 3; ++i) {
        d[i] = get(m, i) - p[i];
        u[i] = p[3 + i] * d[i] * (1.0f / kGravity_m_s2);
        r += u[i] * u[i];
      }
      for (uint8_t i = 0; i < 3; ++i) {
        row[i] = -2.0f * u[i] * p[3 + i] * (1.0f / kGravity_m_s2);
        row[3 + i] = 2.0f * u[i] * d[i] * (1.0f / kGravity_m_s2);
      }
      for (uint8_t i = 0; i < 6; ++i) {
        jtr[i] -= row[i] * r;
        for (uint8_t j = i; j < 6; ++j) jtj[upper(i, j, 6)] += row[i] * row[j];
      }
    }
    for (uint8_t i = 0; i < 6; ++i) jtj[upper(i, i, 6)] *= 1.0001f;  // a touch of damping
    if (!cholesky_solve(jtj, jtr, 6)) return f;
    for (uint8_t i = 0; i < 6; ++i) p[i] += jtr[i];
  }
  float ss = 0;
  for (uint8_t k = 0; k < points; ++k) {
    const quad::Vec3f& m = k < 6 ? means[k] : more[k - 6];
    quad::Vec3f c;
    for (uint8_t i = 0; i < 3; ++i) set(c, i, p[3 + i] * (get(m, i) - p[i]));
    const float e = norm(c) - kGravity_m_s2;
    ss += e * e;
  }
  f.offset_m_s2 = {p[0], p[1], p[2]};
  f.scale = {p[3], p[4], p[5]};
  f.residual_m_s2 = sqrtf(ss / points);
  f.ok = true;
  for (uint8_t i = 0; i < 3; ++i) {
    if (!(fabsf(p[i]) <= kMaxAccelOffset_m_s2) || !(p[3 + i] >= kMinAccelScale && p[3 + i] <= kMaxAccelScale)) f.ok = false;
  }
  if (!(f.residual_m_s2 <= kMaxSixPositionResidual_m_s2)) f.ok = false;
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
  for (uint8_t sweep = 0; sweep < 12; ++sweep) {
    const float off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const float diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-14f * diag) break;
    for (uint8_t p = 0; p < 2; ++p) {
      for (uint8_t q = (uint8_t)(p + 1); q < 3; ++q) {
        if (a[p][q] == 0.0f) continue;
        const float theta = (a[q][q] - a[p][p]) / (2.0f * a[p][q]);
        const float t = (theta >= 0 ? 1.0f : -1.0f) / (fabsf(theta) + sqrtf(theta * theta + 1.0f));
        const float c = 1.0f / sqrtf(t * t + 1.0f), sn = t * c;
        for (uint8_t k = 0; k < 3; ++k) {  // a = J' a J
          const float akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - sn * akq;
          a[k][q] = sn * akp + c * akq;
        }
        for (uint8_t k = 0; k < 3; ++k) {
          const float apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - sn * aqk;
          a[q][k] = sn * apk + c * aqk;
        }
        for (uint8_t k = 0; k < 3; ++k) {
          const float vkp = v[3 * k + p], vkq = v[3 * k + q];
          v[3 * k + p] = c * vkp - sn * vkq;
          v[3 * k + q] = sn * vkp + c * vkq;
        }
      }
    }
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
  for (uint8_t i = 0; i < 9; ++i) {
    atb_[i] += row[i];
    for (uint8_t j = i; j < 9; ++j) ata_[upper(i, j, 9)] += row[i] * row[j];
  }
  if (n_ == 0) min_ = max_ = m;
  if (n_ < 0xFFFF) ++n_;
  for (uint8_t i = 0; i < 3; ++i) {
    const float c = get(m, i);
    if (c < get(min_, i)) set(min_, i, c);
    if (c > get(max_, i)) set(max_, i, c);
  }
  // Direction from the running centre (the middle of the ranges seen so far).
  const quad::Vec3f d = {m.x - 0.5f * (min_.x + max_.x), m.y - 0.5f * (min_.y + max_.y), m.z - 0.5f * (min_.z + max_.z)};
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
  float c[3] = {0, 0, 0};
  for (uint8_t i = 0; i < 3; ++i) {
    for (uint8_t j = 0; j < 3; ++j) {
      float inv = 0;
      for (uint8_t k = 0; k < 3; ++k) inv += v[3 * i + k] * v[3 * j + k] / e[k];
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
    for (uint8_t k = 0; k < 3; ++k) inv += v[3 * i + k] * v[3 * i + k] / e[k];
    const float half = sqrtf(s * inv) * kScale_gauss;
    if (get(max_, i) - get(min_, i) < 1.5f * half) r.covered = false;
  }
  r.ok = r.covered && coverage() >= kMinCoverageBins && n_ >= kMinCompassSamples &&
         r.residual <= kMaxCompassResidual && r.axis_ratio <= kMaxSoftIronRatio &&
         r.field_gauss >= kMinField_gauss && r.field_gauss <= kMaxField_gauss;
  return r;
}

}  // namespace calibration
