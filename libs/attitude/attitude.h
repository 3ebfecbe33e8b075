// SPDX-License-Identifier: BSD-3-Clause
// attitude.h - attitude and height from the GY-80: gyro bias calibration at start-up, roll and
// pitch from the accelerometer, the paper's complementary filter, tilt-compensated compass
// heading, and barometric altitude. Float throughout, pure (dt comes in), no clock.
//
// Frames as in quad_types.h: body x forward, y right, z down; roll right side down, pitch nose
// up, yaw nose right, all positive. Level and still the accelerometer reads f = (0, 0, -g).
//
// Complementary filter (paper Eq. "Complementary"): angle = a (angle + rate dt) + (1 - a) accel,
// with a = tau / (tau + dt). NOTES.md slip 5: the paper calls a a cut-off frequency; it is a
// blend weight. tau is the time constant: below 1 / (2 pi tau) the accelerometer angle wins,
// above it the integrated gyro. The blend is written angle = pred + (1 - a) wrap(accel - pred)
// (the same thing, but correct across +-180 deg).
//   rate: by default the Euler-angle rates from the body rates (phi' = p + (q sin phi +
//   r cos phi) tan theta, theta' = q cos phi - r sin phi, psi' = (q sin phi + r cos phi) /
//   cos theta); Kinematics::kPaperSmallAngle integrates p, q, r directly as the paper's code did
//   (wrong by r sin phi in pitch when yawing while banked).
//   The accelerometer is left out of a step when |f| differs from g by more than
//   accel_gate_fraction (MultiWii: 0.15): then it measures manoeuvre, not gravity.
#pragma once

#include <stdint.h>

#include "quad_types.h"

namespace attitude {

constexpr float kGravity_m_s2 = 9.80665f;
constexpr float kPi = 3.14159265358979f;

// Angle into (-pi, pi].
float wrap_pi(float angle_rad);

struct Tilt {
  float roll_rad;
  float pitch_rad;
};
// Roll and pitch of a still accelerometer: roll = atan2(-fy, -fz),
// pitch = atan2(fx, sqrt(fy^2 + fz^2)) (so |pitch| <= 90 deg, and roll is valid upside down).
Tilt tilt_from_accel(const quad::Vec3f& f_m_s2);

// Magnetic heading from north, (-pi, pi], of a body-frame field at a known roll and pitch,
// plus declination (east positive): the horizontal components are
//   Xh = mx cos(theta) + (my sin(phi) + mz cos(phi)) sin(theta),  Yh = my cos(phi) - mz sin(phi),
// and heading = atan2(-Yh, Xh). Hard-iron offsets must already be subtracted (Heading does).
float tilt_compensated_heading_rad(const quad::Vec3f& mag_body, float roll_rad, float pitch_rad, float declination_rad);

// Altitude of pressure p over the reference pressure p_ref (standard atmosphere, the BMP085
// datasheet's formula): h = 44330 m (1 - (p / p_ref)^(1 / 5.255)).
float pressure_altitude_m(float pressure_pa, float reference_pa);

// Acceleration in the earth frame (north, east, down; m/s^2) from the accelerometer's specific
// force in the body frame: a = R(roll, pitch, yaw) f + (0, 0, g), R the body-to-NED rotation of
// the Z-Y-X Euler angles. Zero when still, whatever the attitude. For the GPS Kalman filter.
quad::Vec3f earth_acceleration_m_s2(const quad::AttitudeState& attitude, const quad::Vec3f& specific_force_m_s2);
// The same from the angles' sines and cosines (the complementary filter keeps roll's and pitch's).
quad::Vec3f earth_acceleration_m_s2(float sin_roll, float cos_roll, float sin_pitch, float cos_pitch, float sin_yaw,
                                    float cos_yaw, const quad::Vec3f& specific_force_m_s2);
// sin by a minimax polynomial (degree 7, odd) after folding into [-pi/2, pi/2]: within 8e-7 of
// sin in [-3 pi/2, 3 pi/2] (the fit's 5.9e-7 plus the fold's and float rounding; the host test
// checks the whole interval; wrap larger angles first). ~1,400 cycles on the AVR against sinf's 1,900 (quad-bench attitude.sin_poly).
float sin_poly(float angle_rad);
// sin and cos of one angle in [-pi, pi] for the price of sin_poly and sqrtf (cosf costs as much
// as sinf on the AVR; the sign from the quadrant). cos = sqrt(1 - sin^2) magnifies sin's error by
// tan: off by up to ~1.2e-3 within 1e-3 rad of +-90 deg, where the cosine is small, 2.5e-6 at
// 75 deg: fine for rotating a vector, not for dividing by a cosine near zero.
void sin_cos(float angle_rad, float& s, float& c);

// ---- gyro bias at start-up --------------------------------------------------------------
// Averages the gyro over a window of samples, accepted only if the craft was still through it:
// every gyro axis within max_gyro_span (max - min), every accelerometer axis within
// max_accel_span, |mean f| within gravity_tolerance of g, and the mean rate below max_bias (a
// steady turn passes the span test but not this). A rejected window starts over.
class GyroBiasCalibrator {
 public:
  struct Config {
    uint16_t samples = 200;             // 2 s at 100 Hz
    float max_gyro_span_rad_s = 0.05f;  // ~3 deg/s peak to peak: well above L3G4200D noise
    float max_accel_span_m_s2 = 0.6f;
    float gravity_tolerance = 0.1f;  // fraction of g
    float max_bias_rad_s = 0.35f;    // 20 deg/s: past the L3G4200D's +-15 dps zero-rate level
  };
  enum class Status : uint8_t { kCollecting, kDone };
  enum class Rejection : uint8_t { kNone, kGyroMoved, kAccelMoved, kNotOneG, kBiasTooLarge };

  void start(const Config& config);
  void start();  // with the default Config
  Status add(const quad::Vec3f& gyro_rad_s, const quad::Vec3f& accel_m_s2);

  bool done() const { return done_; }
  quad::Vec3f bias_rad_s() const { return bias_; }
  uint16_t rejections() const { return rejections_; }
  Rejection last_rejection() const { return last_rejection_; }
  uint16_t collected() const { return count_; }

 private:
  void restart_window();

  Config config_;
  quad::Vec3f sum_g_ = {0, 0, 0}, min_g_ = {0, 0, 0}, max_g_ = {0, 0, 0};
  quad::Vec3f sum_a_ = {0, 0, 0}, min_a_ = {0, 0, 0}, max_a_ = {0, 0, 0};
  quad::Vec3f bias_ = {0, 0, 0};
  uint16_t count_ = 0;
  uint16_t rejections_ = 0;
  Rejection last_rejection_ = Rejection::kNone;
  bool done_ = false;
};

// ---- complementary filter ----------------------------------------------------------------
enum class Kinematics : uint8_t { kEulerRates, kPaperSmallAngle };

struct ComplementaryConfig {
  float tau_s = 1.0f;                 // roll/pitch time constant: a = tau / (tau + dt)
  float accel_gate_fraction = 0.15f;  // use the accelerometer only when ||f| - g| <= this * g
  Kinematics kinematics = Kinematics::kEulerRates;
  float heading_tau_s = 5.0f;  // yaw: gyro integration pulled towards the compass
};

class ComplementaryFilter {
 public:
  void configure(const ComplementaryConfig& config);
  const ComplementaryConfig& config() const { return config_; }

  // Starts from the accelerometer's tilt (and a heading, if known).
  void reset(const quad::Vec3f& accel_m_s2, float yaw_rad = 0.0f);
  // One step. gyro: body rates with the bias already removed. correct_tilt = false integrates
  // the gyro only; the next correcting step then weighs the accelerometer over the time since
  // the last correction, a = tau / (tau + that time), so the filter's time constant stays tau.
  void update(const quad::Vec3f& gyro_rad_s, const quad::Vec3f& accel_m_s2, float dt_s, bool correct_tilt = true);
  // Pulls yaw towards a compass heading measured now, with weight dt / (heading_tau + dt).
  void correct_heading(float heading_rad, float dt_s);

  float roll_rad() const { return roll_; }
  float pitch_rad() const { return pitch_; }
  float yaw_rad() const { return yaw_; }
  bool accel_used() const { return accel_used_; }
  // The blend weight a = tau / (tau + dt) of the last update.
  float blend_weight() const { return a_; }
  // sin/cos of the current roll and pitch, for the heading's tilt compensation. Computed when
  // first asked for after a change and kept: the Euler rates of the next update reuse them, and
  // in the paper's mode they cost nothing unless a heading is computed.
  float sin_roll() const {
    refresh_trig();
    return sr_;
  }
  float cos_roll() const {
    refresh_trig();
    return cr_;
  }
  float sin_pitch() const {
    refresh_trig();
    return sp_;
  }
  float cos_pitch() const {
    refresh_trig();
    return cp_;
  }

 private:
  void refresh_trig() const;

  ComplementaryConfig config_;
  float roll_ = 0.0f, pitch_ = 0.0f, yaw_ = 0.0f;
  mutable float sr_ = 0.0f, cr_ = 1.0f, sp_ = 0.0f, cp_ = 1.0f;
  mutable bool trig_valid_ = true;
  float a_ = 0.0f, a_dt_s_ = -1.0f;  // a for the dt it was computed for
  float tilt_dt_s_ = 0.0f;           // gyro-only time since the last tilt correction
  float w_heading_ = 0.0f, w_dt_s_ = -1.0f;
  float gate_lo2_ = 0.0f, gate_hi2_ = 0.0f;  // (1 -+ gate)^2 g^2
  bool accel_used_ = false;
};

// ---- compass heading with calibration ---------------------------------------------------
struct HeadingConfig {
  quad::Vec3f hard_iron_gauss = {0.0f, 0.0f, 0.0f};  // body frame, subtracted from the reading
  float declination_rad = 0.0f;                      // true = magnetic + declination (east +)
};
float heading_rad(const HeadingConfig& config, const quad::Vec3f& mag_body_gauss, float roll_rad, float pitch_rad);

// ---- barometric altitude ------------------------------------------------------------------
// The start point's pressure is the mean of the first reference_samples readings; altitude is
// relative to it, up positive (AttitudeState::altitude_m).
class BaroAltitude {
 public:
  explicit BaroAltitude(uint8_t reference_samples = 20) : wanted_(reference_samples ? reference_samples : 1) {}
  // Returns true once the reference is set (the sample then gives an altitude).
  bool add(float pressure_pa);
  bool referenced() const { return count_ >= wanted_; }
  float reference_pa() const { return reference_pa_; }
  float altitude_m() const { return altitude_m_; }
  void rereference() {
    count_ = 0;
    sum_pa_ = 0.0f;
  }

 private:
  float sum_pa_ = 0.0f;
  float reference_pa_ = 0.0f;
  float altitude_m_ = 0.0f;
  uint8_t count_ = 0;
  uint8_t wanted_;
};

// ---- the craft's own acceleration from GPS velocity ---------------------------------------
// On a multirotor in sustained horizontal acceleration the accelerometer reads thrust / m along
// body z, which looks level: the filter then drifts towards level while the craft is tilted (the
// mission overflew its waypoints by this). ArduPilot's DCM compares the accelerometer with
// R^T (g - a) instead, a the earth-frame acceleration from successive GPS velocities; this is
// that a. Horizontal only (NMEA gives no vertical speed). Successive velocity fixes are
// differenced, so a is the mean over the last fix interval (1 s on the EM-406a, late by about
// half of it): good for the seconds-long accelerations that fool the filter, not for gusts.
class GpsAcceleration {
 public:
  struct Config {
    float max_interval_s = 2.5f;  // two fixes further apart than this give no acceleration
    float max_age_s = 2.5f;       // an acceleration older than this is no longer applied
    float max_m_s2 = 9.0f;        // a larger difference is a glitch, not a manoeuvre: none
  };
  void configure(const Config& config) {
    config_ = config;
    clear();
  }
  void clear() {
    have_velocity_ = false;
    valid_ = false;
    north_m_s2_ = 0.0f;
    east_m_s2_ = 0.0f;
  }
  // A velocity fix (north, east, m/s) received at t_ms (the caller's clock, wrap-safe).
  void add_velocity(float north_m_s, float east_m_s, uint32_t t_ms);
  // The acceleration to apply at now_ms: zero without two recent fixes.
  bool valid(uint32_t now_ms) const;
  float north_m_s2(uint32_t now_ms) const { return valid(now_ms) ? north_m_s2_ : 0.0f; }
  float east_m_s2(uint32_t now_ms) const { return valid(now_ms) ? east_m_s2_ : 0.0f; }

 private:
  Config config_;
  float last_north_m_s_ = 0.0f, last_east_m_s_ = 0.0f;
  float north_m_s2_ = 0.0f, east_m_s2_ = 0.0f;
  uint32_t last_t_ms_ = 0;
  bool have_velocity_ = false;
  bool valid_ = false;
};

// The accelerometer's specific force with the craft's own acceleration taken out, f - R^T a,
// leaving what gravity alone would make it read (-R^T g). a is given in the heading frame
// (forward = a_n cos(yaw) + a_e sin(yaw), right = -a_n sin(yaw) + a_e cos(yaw), level,
// horizontal), and roll and pitch as their sines and cosines (the filter keeps them).
quad::Vec3f remove_acceleration(const quad::Vec3f& f_m_s2, float forward_m_s2, float right_m_s2, float sin_roll,
                                float cos_roll, float sin_pitch, float cos_pitch);

// ---- the estimator the loop calls ---------------------------------------------------------
// The step an estimator update should integrate over, from two sample timestamps (wrap-safe):
// the time the samples really span, so a missed tick makes it longer, bounded so a stall cannot
// turn into one huge step and a repeated timestamp into none.
constexpr float kMinSampleDt_s = 0.001f;
constexpr float kMaxSampleDt_s = 0.05f;
float sample_dt_s(uint32_t t_us, uint32_t previous_t_us);

// Gyro bias removal, the complementary filter, compass heading and barometric altitude, filling
// the AttitudeState a control law sees. A sensor missing from `healthy` is left out: no
// accelerometer -> gyro only; no gyro -> rates 0 (angles held, still pulled by the
// accelerometer); no compass -> yaw from the gyro alone.
class Estimator {
 public:
  struct Config {
    ComplementaryConfig filter;
    HeadingConfig heading;
    bool use_compass = true;
    // While the GPS acceleration is known (aided) the accelerometer weighs less: tau times
    // aided_tau_factor (4 s, near ArduPilot DCM's AHRS_RP_P 0.2). The GPS acceleration is a
    // second late, so through the start and end of a manoeuvre the corrected reference is still
    // off, and the gyro is the better judge; without GPS the accelerometer is all there is.
    float aided_tau_factor = 4.0f;
    // A step whose new compass reading corrects yaw leaves the accelerometer's tilt correction
    // to the next step (never two in a row): the tilt's two atan2f and the heading's never load
    // one loop iteration (~7,000 cycles off the compass iterations on the ATmega2560, which are
    // the longest). The filter's time constant is unchanged (ComplementaryFilter::update).
    bool tilt_skips_compass_steps = true;
    // Lower rates for the two corrections (0: every step they can run on). The tilt correction
    // (~7,500 cycles: two atan2f and a sqrtf) and the compass's (~5,000: an atan2f) pull the
    // gyro's integral with time constants of seconds (tau_s, heading_tau_s), so a few tens of
    // hertz is plenty; each weighs the time since its last run, so the time constants stay as
    // configured and the lag is at most one interval's worth of the error (interval / tau).
    // In seconds, so 100, 200 and 400 Hz loops correct equally often.
    float tilt_interval_s = 0.0f;
    float heading_interval_s = 0.0f;
  };

  void configure(const Config& config);
  void set_gyro_bias(const quad::Vec3f& bias_rad_s) { bias_ = bias_rad_s; }
  // Angles from the accelerometer (and the compass, if healthy), as at the end of calibration.
  void reset(const quad::ImuSample& sample);
  // One loop iteration. fresh: imu::Imu::fresh() (SensorBit); the compass corrects yaw only
  // when it has a new reading.
  void update(const quad::ImuSample& sample, uint8_t fresh, float dt_s);
  // A new barometer reading: altitude above the start point (after its reference is taken).
  void update_baro(const quad::BaroSample& baro);
  // The craft's earth-frame horizontal acceleration (north, east, m/s^2; GpsAcceleration),
  // taken out of the accelerometer before it corrects roll and pitch, until the next call.
  // aided false (the default, and what no GPS fix gives) leaves the accelerometer as it is.
  // Rotated into the heading frame here with the yaw of now: call it at a few hertz, not per step.
  void set_earth_acceleration(float north_m_s2, float east_m_s2, bool aided);
  // earth_acceleration_m_s2(state(), f) with the filter's kept sines and cosines (four of the six
  // sinf/cosf saved).
  quad::Vec3f earth_acceleration_m_s2(const quad::Vec3f& specific_force_m_s2) const;

  const quad::AttitudeState& state() const { return state_; }
  const ComplementaryFilter& filter() const { return filter_; }
  const BaroAltitude& baro_altitude() const { return baro_; }

 private:
  float heading(const quad::Vec3f& mag_body) const;

  Config config_;
  ComplementaryFilter filter_;
  BaroAltitude baro_;
  quad::Vec3f bias_ = {0.0f, 0.0f, 0.0f};
  quad::AttitudeState state_ = {};
  float compass_dt_s_ = 0.0f;                                  // time since the compass last corrected yaw
  float accel_forward_m_s2_ = 0.0f, accel_right_m_s2_ = 0.0f;  // set_earth_acceleration
  bool aided_ = false;                                         // the filter runs with the longer tau
  bool tilt_skipped_ = false;                                  // the last step left its tilt correction to this one
  float tilt_wait_s_ = 0.0f;                                   // time since the last tilt correction
};

}  // namespace attitude
