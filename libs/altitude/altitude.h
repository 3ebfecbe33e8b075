// SPDX-License-Identifier: BSD-3-Clause
// altitude.h - height and climb rate from the barometer and the accelerometer, the altitude-hold
// flight mode, the hover collective learnt in flight, and the landing detector of a controlled
// descent. Float, pure (dt comes in), no clock. docs/altitude.md says why each number is what it is.
//
// Vertical estimator: ArduCopter's third-order complementary filter (AP_InertialNav, the
// steady-state form of a Kalman filter on height, climb rate and an accelerometer bias): the
// earth-frame vertical acceleration is integrated twice, and every barometer height corrects
// height, climb rate and the bias with gains 3/tau, 3/tau^2, 1/tau^3 (all three poles at -1/tau).
// Below the filter's 1/tau the barometer wins (no drift), above it the accelerometer (no baro
// noise, no baro lag). Without a barometer reading it coasts on the accelerometer for coast_s,
// then reports itself invalid (the firmware then falls back to the fixed collective).
// Near the ground with the rotors turning, downwash raises the static pressure at the sensor and
// the barometer reads low (ground effect; ArduPilot's EK3_GND_EFF_DZ): a barometer height up to
// ground_effect_dead_zone_m below the estimate is ignored there. On the ground disarmed the
// height is pinned to 0 (the take-off point), the barometer's offset follows its thermal drift
// and the accelerometer's vertical bias is measured directly.
#pragma once

#include <stdint.h>

#include "quad_types.h"

namespace altitude {

constexpr float kGravity_m_s2 = 9.80665f;

// The earth-frame vertical acceleration, up positive, from the accelerometer's specific force
// (body frame, still and level about (0, 0, -g)) and the sines and cosines of roll and pitch (the
// attitude filter keeps them): a_up = -(-sin(theta) fx + sin(phi) cos(theta) fy +
// cos(phi) cos(theta) fz) - g, the third row of the body-to-NED rotation.
float up_acceleration_m_s2(const quad::Vec3f& f_m_s2, float sin_roll, float cos_roll, float sin_pitch, float cos_pitch);

struct EstimatorConfig {
  float time_constant_s = 2.5f;            // AP_InertialNav TC_Z (ArduCopter's default was 5 s)
  float coast_s = 2.0f;                    // no barometer for this long: invalid
  float max_baro_dt_s = 0.2f;              // one correction integrates at most this long
  float max_bias_m_s2 = 2.0f;              // the accelerometer's bias is believed within this
  float ground_effect_height_m = 1.0f;     // below this (rotors turning): the dead zone applies
  float ground_effect_dead_zone_m = 0.5f;  // ArduPilot's EK3_GND_EFF_DZ is 4 m (larger craft)
  float ground_tau_s = 2.0f;               // on the ground: baro offset and bias follow this fast
};

class VerticalEstimator {
 public:
  explicit VerticalEstimator(const EstimatorConfig& config = EstimatorConfig()) { configure(config); }
  void configure(const EstimatorConfig& config);
  void reset();  // invalid until the next barometer height

  // Every loop iteration: the earth-frame vertical acceleration (up_acceleration_m_s2()). dt_s
  // outside (0, 0.1] or a non-finite acceleration integrates nothing (time still counts).
  void predict(float up_accel_m_s2, float dt_s);
  // A new barometer height (any fixed reference, up positive). A non-finite one is ignored.
  void correct(float baro_height_m);
  // True on the ground with the rotors stopped (disarmed): the height is the take-off point's.
  void set_on_ground(bool on_ground) { on_ground_ = on_ground; }
  // The rotors are turning (armed): the ground-effect dead zone applies below its height.
  void set_rotors_turning(bool turning) { rotors_ = turning; }

  bool valid() const { return baro_seen_ && since_baro_s_ < config_.coast_s; }
  float height_m() const { return h_; }            // above the take-off point, up positive
  float climb_rate_m_s() const { return v_; }      // up positive
  float accel_bias_m_s2() const { return -c_; }    // what the accelerometer reads too much, up
  float baro_offset_m() const { return offset_; }  // the barometer's height of the take-off point
  float since_baro_s() const { return since_baro_s_; }

 private:
  EstimatorConfig config_;
  float k1_ = 0, k2_ = 0, k3_ = 0;  // 3/tau, 3/tau^2, 1/tau^3
  float h_ = 0, v_ = 0, c_ = 0;     // height, climb rate, acceleration correction (= -bias)
  float offset_ = 0;
  float since_baro_s_ = 0;
  bool baro_seen_ = false;
  bool on_ground_ = false;
  bool rotors_ = false;
};

// ---- altitude hold: the throttle stick as a climb-rate command ----------------------------
struct HoldConfig {
  float deadband = 0.1f;         // of the stick's travel each side of centre (ArduCopter THR_DZ 100/1000)
  float climb_max_m_s = 2.5f;    // full stick up (ArduCopter PILOT_SPEED_UP 250 cm/s)
  float descend_max_m_s = 2.5f;  // full stick down (PILOT_SPEED_DN 0: the same as up)
  float accel_max_m_s2 = 2.5f;   // the climb-rate command slews at most this (PILOT_ACCEL_Z 250 cm/s/s)
  float leash_m = 1.5f;          // the height target stays this close to the estimate
  float engage_height_m = 0.3f;  // engages only this far above the take-off point (in the air)
};

// The climb rate the throttle stick (collective 0..1, centre 0.5) asks for: 0 inside the dead
// band, then linear to the limits at the ends.
float stick_climb_rate_m_s(float stick, const HoldConfig& config);

class AltitudeHold {
 public:
  explicit AltitudeHold(const HoldConfig& config = HoldConfig()) : config_(config) {}
  // Every iteration. requested: the mode switch; valid: the estimate; flying: armed, pilot flying.
  // Engages (target = the height now) when all hold and the craft is engage_height_m up;
  // disengages when any fails. Returns whether it is active.
  bool update(bool requested, bool valid, bool flying, float height_m, float climb_rate_m_s, float dt_s, float stick);
  bool active() const { return active_; }
  // The pilot's setpoints with the vertical axis in kAltitude: the target height, the slewed
  // stick climb rate as feed-forward, hover_collective as the collective's feed-forward.
  quad::Setpoints apply(const quad::Setpoints& pilot, float hover_collective) const;
  float target_m() const { return target_m_; }
  float climb_command_m_s() const { return rate_m_s_; }

 private:
  HoldConfig config_;
  float target_m_ = 0, rate_m_s_ = 0;
  bool active_ = false;
};

// ---- the hover collective, learnt in flight (ArduCopter MOT_HOVER_LEARN) --------------------
struct HoverConfig {
  float initial = 0.5f;             // until learnt (the airframe's estimate)
  float time_constant_s = 5.0f;     // ArduCopter AC_MOTORS_THST_HOVER_TC is 10 s
  float min = 0.2f, max = 0.8f;     // AP_MOTORS_THST_HOVER_MIN/MAX 0.125/0.6875, widened
  float max_climb_rate_m_s = 0.5f;  // learning only near a steady hover (ArduCopter: 0.6 m/s)
  float min_body_z_up = 0.985f;     // and near level (10 deg): tilt needs more collective
  float min_height_m = 1.0f;        // and out of ground effect (not while touching down)
};

class HoverLearner {
 public:
  explicit HoverLearner(const HoverConfig& config = HoverConfig()) : config_(config), hover_(config.initial) {}
  // collective: what the law commanded; flying: airborne() below. body_z_up: cos roll cos pitch.
  void update(float collective, bool flying, float height_m, float climb_rate_m_s, float body_z_up, float dt_s);
  float hover() const { return hover_; }

 private:
  HoverConfig config_;
  float hover_;
  float weight_ = 0, weight_dt_s_ = -1;  // dt / (tau + dt) for the dt it was computed for (a division less)
};

// ---- landing detector for a controlled descent ----------------------------------------------
// Landed when, with a descent (or a hold) commanded, the estimate shows no vertical motion and
// the law's collective sits below collective_fraction of hover for trigger_ms: the loop is
// pushing down and nothing moves (ArduCopter's land detector: motors at their lower limit,
// climb rate under 1 m/s, for 1 s).
struct LandConfig {
  float max_climb_rate_m_s = 0.3f;
  float collective_fraction = 0.85f;
  uint16_t trigger_ms = 1000;
};

class LandDetector {
 public:
  explicit LandDetector(const LandConfig& config = LandConfig()) : config_(config) {}
  void reset() { ms_ = 0; }
  // mode: what the law was given (only a vertical mode, alt-hold or the controlled descent, can
  // detect a landing); collective: what it commanded. Returns landed().
  bool update(quad::VerticalMode mode, float climb_rate_m_s, float collective, float hover_collective, uint16_t dt_ms);
  bool landed() const { return ms_ >= config_.trigger_ms; }

 private:
  LandConfig config_;
  uint16_t ms_ = 0;
};

// In the air as far as the height logic knows (hover learning): armed, the estimate valid, and
// not landed.
inline bool airborne(bool armed, bool height_valid, bool landed) { return armed && height_valid && !landed; }

// What the safety logic should see as the pilot's throttle: in altitude hold the stick commands a
// climb rate, so "throttle low" (on the ground, auto-disarm, disarm-at-once on link loss) is the
// landing detector's "landed" rather than the stick's position: 0 when landed, else the hover
// collective (also what the failsafe's stage 1 would hold without a valid estimate).
float throttle_for_safety(float stick_collective, bool hold_active, bool landed, float hover_collective);

}  // namespace altitude
