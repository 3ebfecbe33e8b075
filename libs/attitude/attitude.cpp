// SPDX-License-Identifier: BSD-3-Clause
#include "attitude.h"

#include <math.h>
#include <string.h>

namespace attitude {

namespace {
constexpr float kHalfPi = 1.57079632679f;
constexpr float kTwoPi = 6.28318530718f;

// False for NaN and infinities (exponent all ones), from the bits: on the AVR x - x == 0 costs a
// float subtraction and a compare (~200 cycles), and a filter step makes six such checks.
bool finite(float x) {
  uint32_t bits;
  memcpy(&bits, &x, sizeof bits);
  return (bits & 0x7F800000UL) != 0x7F800000UL;
}
bool finite(const quad::Vec3f& v) { return finite(v.x) && finite(v.y) && finite(v.z); }

// Horizontal field components from precomputed trig, then the heading.
float heading_from_trig(const quad::Vec3f& m, float sr, float cr, float sp, float cp, float declination_rad) {
  float xh = m.x * cp + (m.y * sr + m.z * cr) * sp;
  float yh = m.y * cr - m.z * sr;
  return wrap_pi(atan2f(-yh, xh) + declination_rad);
}
}  // namespace

float wrap_pi(float a) {
  if (!finite(a)) return 0.0f;
  if (a > kPi || a <= -kPi) {
    a = fmodf(a + kPi, kTwoPi);
    if (a <= 0.0f) a += kTwoPi;  // fmodf keeps the sign of the dividend
    a -= kPi;
  }
  return a;
}

Tilt tilt_from_accel(const quad::Vec3f& f) {
  Tilt t;
  t.roll_rad = atan2f(-f.y, -f.z);
  t.pitch_rad = atan2f(f.x, sqrtf(f.y * f.y + f.z * f.z));
  return t;
}

float tilt_compensated_heading_rad(const quad::Vec3f& m, float roll_rad, float pitch_rad, float declination_rad) {
  float sr, cr, sp, cp;
  sin_cos(roll_rad, sr, cr);
  sin_cos(pitch_rad, sp, cp);
  return heading_from_trig(m, sr, cr, sp, cp, declination_rad);
}

float heading_rad(const HeadingConfig& c, const quad::Vec3f& mag, float roll_rad, float pitch_rad) {
  quad::Vec3f m = {mag.x - c.hard_iron_gauss.x, mag.y - c.hard_iron_gauss.y, mag.z - c.hard_iron_gauss.z};
  return tilt_compensated_heading_rad(m, roll_rad, pitch_rad, c.declination_rad);
}

namespace {
// (1 + x)^k - 1 by its binomial series to x^4: within |x| <= 0.05 (about +-420 m of the
// reference) the first term left out, c5 x^5 with |c5| = 0.0249, and the tail behind it stay
// under 1e-8, 0.5 mm of altitude; the host test checks 1 mm against the closed form in double.
// quad-bench attitude.estimator_update_baro: 6,236 -> 2,411 cycles, every reading (~1 loop in 3).
constexpr float kBaroExponent = 1.0f / 5.255f;
constexpr float kBaroC2 = kBaroExponent * (kBaroExponent - 1.0f) / 2.0f;
constexpr float kBaroC3 = kBaroC2 * (kBaroExponent - 2.0f) / 3.0f;
constexpr float kBaroC4 = kBaroC3 * (kBaroExponent - 3.0f) / 4.0f;
constexpr float kBaroSeriesLimit = 0.05f;
}  // namespace

float pressure_altitude_m(float pressure_pa, float reference_pa) {
  if (!(pressure_pa > 0.0f) || !(reference_pa > 0.0f)) return 0.0f;
  const float x = (pressure_pa - reference_pa) / reference_pa;
  if (x <= kBaroSeriesLimit && x >= -kBaroSeriesLimit) {
    return -44330.0f * x * (kBaroExponent + x * (kBaroC2 + x * (kBaroC3 + x * kBaroC4)));
  }
  return 44330.0f * (1.0f - powf(pressure_pa / reference_pa, kBaroExponent));
}

namespace {
// Folds a into [-pi/2, pi/2] with the same sine (a -> +-pi - a); true if it did, where the
// cosine changes sign.
bool fold_quarter(float& a) {
  if (a > kHalfPi) {
    a = kPi - a;
    return true;
  }
  if (a < -kHalfPi) {
    a = -kPi - a;
    return true;
  }
  return false;
}
// Remez fit of sin on [0, pi/2] (absolute error, equiripple 5.9e-7), odd terms only.
float sin_quarter(float a) {
  const float a2 = a * a;
  return a * (0.99999661590f + a2 * (-0.16664828382f + a2 * (0.00830632523f + a2 * -0.00018363654f)));
}
}  // namespace

float sin_poly(float a) {
  fold_quarter(a);
  return sin_quarter(a);
}

void sin_cos(float a, float& s, float& c) {
  const bool back = fold_quarter(a);  // one fold gives the sine and the cosine's sign
  s = sin_quarter(a);
  const float t = 1.0f - s * s;  // the fit can pass 1 by 6e-7
  const float cc = t > 0.0f ? sqrtf(t) : 0.0f;
  c = back ? -cc : cc;
}

quad::Vec3f earth_acceleration_m_s2(const quad::AttitudeState& a, const quad::Vec3f& f) {
  float sr, cr, sp, cp, sy, cy;
  sin_cos(a.roll_rad, sr, cr);
  sin_cos(a.pitch_rad, sp, cp);
  sin_cos(a.yaw_rad, sy, cy);
  return earth_acceleration_m_s2(sr, cr, sp, cp, sy, cy, f);
}

quad::Vec3f earth_acceleration_m_s2(float sr, float cr, float sp, float cp, float sy, float cy, const quad::Vec3f& f) {
  // Rows of R = Rz(yaw) Ry(pitch) Rx(roll).
  quad::Vec3f out;
  out.x = cp * cy * f.x + (sr * sp * cy - cr * sy) * f.y + (cr * sp * cy + sr * sy) * f.z;
  out.y = cp * sy * f.x + (sr * sp * sy + cr * cy) * f.y + (cr * sp * sy - sr * cy) * f.z;
  out.z = -sp * f.x + sr * cp * f.y + cr * cp * f.z + 9.80665f;
  return out;
}

// ---- GyroBiasCalibrator -------------------------------------------------------------------

void GyroBiasCalibrator::start() { start(Config()); }

void GyroBiasCalibrator::start(const Config& config) {
  config_ = config;
  if (config_.samples == 0) config_.samples = 1;
  rejections_ = 0;
  last_rejection_ = Rejection::kNone;
  done_ = false;
  bias_ = {0.0f, 0.0f, 0.0f};
  restart_window();
}

void GyroBiasCalibrator::restart_window() {
  count_ = 0;
  sum_g_ = {0.0f, 0.0f, 0.0f};
  sum_a_ = sum_g_;
}

namespace {
void accumulate(const quad::Vec3f& v, bool first, quad::Vec3f& sum, quad::Vec3f& lo, quad::Vec3f& hi) {
  if (first) {
    lo = hi = v;
  } else {
    lo.x = v.x < lo.x ? v.x : lo.x;
    lo.y = v.y < lo.y ? v.y : lo.y;
    lo.z = v.z < lo.z ? v.z : lo.z;
    hi.x = v.x > hi.x ? v.x : hi.x;
    hi.y = v.y > hi.y ? v.y : hi.y;
    hi.z = v.z > hi.z ? v.z : hi.z;
  }
  sum.x += v.x;
  sum.y += v.y;
  sum.z += v.z;
}
bool span_within(const quad::Vec3f& lo, const quad::Vec3f& hi, float span) {
  return hi.x - lo.x <= span && hi.y - lo.y <= span && hi.z - lo.z <= span;
}
}  // namespace

GyroBiasCalibrator::Status GyroBiasCalibrator::add(const quad::Vec3f& gyro, const quad::Vec3f& accel) {
  if (done_) return Status::kDone;
  if (!finite(gyro) || !finite(accel)) {  // garbage is movement as far as we can tell
    ++rejections_;
    last_rejection_ = Rejection::kGyroMoved;
    restart_window();
    return Status::kCollecting;
  }
  accumulate(gyro, count_ == 0, sum_g_, min_g_, max_g_);
  accumulate(accel, count_ == 0, sum_a_, min_a_, max_a_);
  ++count_;
  // Reject as soon as the window can no longer pass, so a bump restarts at once.
  Rejection r = Rejection::kNone;
  if (!span_within(min_g_, max_g_, config_.max_gyro_span_rad_s)) {
    r = Rejection::kGyroMoved;
  } else if (!span_within(min_a_, max_a_, config_.max_accel_span_m_s2)) {
    r = Rejection::kAccelMoved;
  } else if (count_ >= config_.samples) {
    float inv = 1.0f / (float)count_;
    quad::Vec3f g = {sum_g_.x * inv, sum_g_.y * inv, sum_g_.z * inv};
    quad::Vec3f a = {sum_a_.x * inv, sum_a_.y * inv, sum_a_.z * inv};
    float a2 = a.x * a.x + a.y * a.y + a.z * a.z;
    float lo = (1.0f - config_.gravity_tolerance) * kGravity_m_s2;
    float hi = (1.0f + config_.gravity_tolerance) * kGravity_m_s2;
    float b2 = g.x * g.x + g.y * g.y + g.z * g.z;
    if (a2 < lo * lo || a2 > hi * hi) {
      r = Rejection::kNotOneG;
    } else if (b2 > config_.max_bias_rad_s * config_.max_bias_rad_s) {
      r = Rejection::kBiasTooLarge;
    } else {
      bias_ = g;
      done_ = true;
      last_rejection_ = Rejection::kNone;
      return Status::kDone;
    }
  }
  if (r != Rejection::kNone) {
    ++rejections_;
    last_rejection_ = r;
    restart_window();
  }
  return Status::kCollecting;
}

// ---- ComplementaryFilter --------------------------------------------------------------------

void ComplementaryFilter::configure(const ComplementaryConfig& config) {
  config_ = config;
  float lo = (1.0f - config_.accel_gate_fraction) * kGravity_m_s2;
  float hi = (1.0f + config_.accel_gate_fraction) * kGravity_m_s2;
  gate_lo2_ = lo > 0.0f ? lo * lo : 0.0f;
  gate_hi2_ = hi * hi;
  a_dt_s_ = -1.0f;
  w_dt_s_ = -1.0f;
}

void ComplementaryFilter::refresh_trig() const {
  if (trig_valid_) return;
  trig_valid_ = true;
  sin_cos(roll_, sr_, cr_);
  sin_cos(pitch_, sp_, cp_);
}

void ComplementaryFilter::reset(const quad::Vec3f& accel, float yaw_rad) {
  if (gate_hi2_ == 0.0f) configure(config_);
  if (finite(accel)) {
    Tilt t = tilt_from_accel(accel);
    roll_ = t.roll_rad;
    pitch_ = t.pitch_rad;
  }
  yaw_ = wrap_pi(yaw_rad);
  trig_valid_ = false;
  tilt_dt_s_ = 0.0f;
}

void ComplementaryFilter::update(const quad::Vec3f& w, const quad::Vec3f& f, float dt, bool correct_tilt) {
  if (gate_hi2_ == 0.0f) configure(config_);
  if (!(dt > 0.0f) || !finite(dt) || !finite(w)) return;

  float roll_rate, pitch_rate, yaw_rate;
  if (config_.kinematics == Kinematics::kEulerRates) {
    refresh_trig();  // of the angles at the start of the step
    // Near +-90 deg pitch the Euler rates blow up: hold cos(theta) away from zero.
    float cp = cp_ < 0.01f ? 0.01f : cp_;
    float inv_cp = 1.0f / cp;
    float t = w.y * sr_ + w.z * cr_;  // q sin(phi) + r cos(phi)
    roll_rate = w.x + t * sp_ * inv_cp;
    pitch_rate = w.y * cr_ - w.z * sr_;
    yaw_rate = t * inv_cp;
  } else {
    roll_rate = w.x;
    pitch_rate = w.y;
    yaw_rate = w.z;
  }
  float roll_pred = roll_ + roll_rate * dt;
  float pitch_pred = pitch_ + pitch_rate * dt;
  yaw_ = wrap_pi(yaw_ + yaw_rate * dt);

  tilt_dt_s_ += dt;
  accel_used_ = false;
  if (correct_tilt) {
    float f2 = f.x * f.x + f.y * f.y + f.z * f.z;
    accel_used_ = finite(f2) && f2 >= gate_lo2_ && f2 <= gate_hi2_;
  }
  if (accel_used_) {
    const float span = tilt_dt_s_;
    if (span != a_dt_s_) {  // the loop's dt rarely changes: one division per change, not per step
      a_ = config_.tau_s / (config_.tau_s + span);
      a_dt_s_ = span;
    }
    Tilt t = tilt_from_accel(f);
    float k = 1.0f - a_;
    roll_pred += k * wrap_pi(t.roll_rad - roll_pred);
    pitch_pred += k * (t.pitch_rad - pitch_pred);
  }
  // A gated-out step is no correction to catch up on: only skipped ones carry their time over.
  if (correct_tilt) tilt_dt_s_ = 0.0f;
  roll_ = wrap_pi(roll_pred);
  pitch_ = pitch_pred > kHalfPi ? kHalfPi : (pitch_pred < -kHalfPi ? -kHalfPi : pitch_pred);
  trig_valid_ = false;
}

void ComplementaryFilter::correct_heading(float heading, float dt) {
  if (!(dt > 0.0f) || !finite(heading)) return;
  if (dt != w_dt_s_) {
    w_heading_ = dt / (config_.heading_tau_s + dt);
    w_dt_s_ = dt;
  }
  yaw_ = wrap_pi(yaw_ + w_heading_ * wrap_pi(heading - yaw_));
}

// ---- BaroAltitude ---------------------------------------------------------------------------

bool BaroAltitude::add(float pressure_pa) {
  if (!finite(pressure_pa) || !(pressure_pa > 0.0f)) return referenced();
  if (count_ < wanted_) {
    sum_pa_ += pressure_pa;
    if (++count_ == wanted_) {
      reference_pa_ = sum_pa_ / (float)count_;
      altitude_m_ = 0.0f;
    }
    return referenced();
  }
  altitude_m_ = pressure_altitude_m(pressure_pa, reference_pa_);
  return true;
}

// ---- GpsAcceleration ------------------------------------------------------------------------

void GpsAcceleration::add_velocity(float vn, float ve, uint32_t t_ms) {
  if (!finite(vn) || !finite(ve)) return;
  const float interval_s = (float)(uint32_t)(t_ms - last_t_ms_) * 0.001f;
  if (have_velocity_ && interval_s > 0.0f) {
    if (interval_s <= config_.max_interval_s) {
      const float k = 1.0f / interval_s;
      const float an = (vn - last_north_m_s_) * k, ae = (ve - last_east_m_s_) * k;
      valid_ = an * an + ae * ae <= config_.max_m_s2 * config_.max_m_s2;
      north_m_s2_ = valid_ ? an : 0.0f;
      east_m_s2_ = valid_ ? ae : 0.0f;
    } else {
      valid_ = false;
    }
  }
  if (have_velocity_ && interval_s <= 0.0f) return;  // a repeated fix says nothing new
  last_north_m_s_ = vn;
  last_east_m_s_ = ve;
  last_t_ms_ = t_ms;
  have_velocity_ = true;
}

bool GpsAcceleration::valid(uint32_t now_ms) const {
  return valid_ && (float)(uint32_t)(now_ms - last_t_ms_) * 0.001f <= config_.max_age_s;
}

quad::Vec3f remove_acceleration(const quad::Vec3f& f, float forward, float right, float sr, float cr, float sp,
                                float cp) {
  // R^T a = Rx(phi)^T Ry(theta)^T (forward, right, 0).
  const float down_part = sp * forward;
  return {f.x - cp * forward, f.y - (cr * right + sr * down_part), f.z - (cr * down_part - sr * right)};
}

// ---- Estimator ------------------------------------------------------------------------------

void Estimator::configure(const Config& config) {
  config_ = config;
  // An interval has passed once the summed steps reach it: a sum of float dt's can fall a
  // rounding short of it, which must not cost a whole extra step. Kept scaled, not scaled per step.
  config_.tilt_interval_s *= 0.999f;
  config_.heading_interval_s *= 0.999f;
  aided_ = false;
  filter_.configure(config.filter);
}

float Estimator::heading(const quad::Vec3f& mag) const {
  const HeadingConfig& h = config_.heading;
  quad::Vec3f m = {mag.x - h.hard_iron_gauss.x, mag.y - h.hard_iron_gauss.y, mag.z - h.hard_iron_gauss.z};
  return heading_from_trig(m, filter_.sin_roll(), filter_.cos_roll(), filter_.sin_pitch(), filter_.cos_pitch(),
                           h.declination_rad);
}

void Estimator::reset(const quad::ImuSample& s) {
  filter_.reset(s.accel_m_s2, 0.0f);
  if (config_.use_compass && (s.healthy & quad::kSensorMag)) {
    filter_.reset(s.accel_m_s2, heading(s.mag_gauss));
  }
  compass_dt_s_ = 0.0f;
  tilt_skipped_ = false;
  tilt_wait_s_ = 0.0f;
  state_.roll_rad = filter_.roll_rad();
  state_.pitch_rad = filter_.pitch_rad();
  state_.yaw_rad = filter_.yaw_rad();
}

void Estimator::update(const quad::ImuSample& s, uint8_t fresh, float dt_s) {
  quad::Vec3f w = {0.0f, 0.0f, 0.0f};
  if (s.healthy & quad::kSensorGyro) {
    w = {s.gyro_rad_s.x - bias_.x, s.gyro_rad_s.y - bias_.y, s.gyro_rad_s.z - bias_.z};
  }
  compass_dt_s_ += dt_s;
  tilt_wait_s_ += dt_s;
  const bool compass_now = config_.use_compass && (s.healthy & quad::kSensorMag) && (fresh & quad::kSensorMag) &&
                           compass_dt_s_ >= config_.heading_interval_s;
  const bool tilt_due = tilt_wait_s_ >= config_.tilt_interval_s;
  const bool defer = config_.tilt_skips_compass_steps && compass_now && !tilt_skipped_;
  const bool correct_tilt = tilt_due && !defer;
  tilt_skipped_ = tilt_due && defer;
  if (correct_tilt) tilt_wait_s_ = 0.0f;
  // An unhealthy accelerometer is given as zero: the gate then leaves it out. The craft's own
  // acceleration is taken out only when the accelerometer is used (six multiplies saved on the
  // other steps).
  quad::Vec3f f = (s.healthy & quad::kSensorAccel) ? s.accel_m_s2 : quad::Vec3f{0.0f, 0.0f, 0.0f};
  if (correct_tilt && (accel_forward_m_s2_ != 0.0f || accel_right_m_s2_ != 0.0f) && (s.healthy & quad::kSensorAccel)) {
    f = remove_acceleration(f, accel_forward_m_s2_, accel_right_m_s2_, filter_.sin_roll(), filter_.cos_roll(),
                            filter_.sin_pitch(), filter_.cos_pitch());
  }
  filter_.update(w, f, dt_s, correct_tilt);
  if (compass_now) {
    filter_.correct_heading(heading(s.mag_gauss), compass_dt_s_);
    compass_dt_s_ = 0.0f;
  }
  state_.roll_rad = filter_.roll_rad();
  state_.pitch_rad = filter_.pitch_rad();
  state_.yaw_rad = filter_.yaw_rad();
  state_.roll_rate_rad_s = w.x;
  state_.pitch_rate_rad_s = w.y;
  state_.yaw_rate_rad_s = w.z;
}

void Estimator::set_earth_acceleration(float an, float ae, bool aided) {
  if (!aided || !finite(an) || !finite(ae)) {
    aided = false;
    an = ae = 0.0f;
  }
  if (aided != aided_) {  // a few times a flight, not per call
    aided_ = aided;
    ComplementaryConfig c = config_.filter;
    if (aided) c.tau_s *= config_.aided_tau_factor;
    filter_.configure(c);
  }
  if (an == 0.0f && ae == 0.0f) {
    accel_forward_m_s2_ = 0.0f;
    accel_right_m_s2_ = 0.0f;
    return;
  }
  float sy, cy;
  sin_cos(filter_.yaw_rad(), sy, cy);
  accel_forward_m_s2_ = an * cy + ae * sy;
  accel_right_m_s2_ = -an * sy + ae * cy;
}

quad::Vec3f Estimator::earth_acceleration_m_s2(const quad::Vec3f& f) const {
  float sy, cy;
  sin_cos(filter_.yaw_rad(), sy, cy);
  return attitude::earth_acceleration_m_s2(filter_.sin_roll(), filter_.cos_roll(), filter_.sin_pitch(),
                                           filter_.cos_pitch(), sy, cy, f);
}

void Estimator::update_baro(const quad::BaroSample& b) {
  if (baro_.add(b.pressure_pa)) state_.altitude_m = baro_.altitude_m();
}

float sample_dt_s(uint32_t t_us, uint32_t previous_t_us) {
  float dt_s = (float)(uint32_t)(t_us - previous_t_us) * 1e-6f;
  if (!(dt_s > kMinSampleDt_s)) return kMinSampleDt_s;
  if (dt_s > kMaxSampleDt_s) return kMaxSampleDt_s;
  return dt_s;
}

}  // namespace attitude
