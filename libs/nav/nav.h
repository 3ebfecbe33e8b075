// SPDX-License-Identifier: BSD-3-Clause
// nav.h - GPS Kalman filter and waypoint navigation, in a local tangent plane (north, east, m).
//
// The paper (Sec. "GPS Library") steers by TinyGPS's courseTo() and distanceBetween(), fuses
// the course with the compass heading, and was testing a Kalman filter on the GPS. Here:
//   fix (gps::NmeaParser) -> gps::LocalFrame offsets -> GpsKalman (position, velocity)
//   -> Navigator: distance -> speed demand -> velocity loop (PI, limits) -> acceleration
//   -> roll/pitch angle setpoints (quad::Setpoints) and a yaw-rate demand from the heading error
//   (waypoint bearing minus the compass heading corrected by the declination).
// Everything is float and fixed-size; time comes in as dt_s.
//
// Frames (quad_types.h): body x forward, y right, z down; positive roll = right side down,
// positive pitch = nose up. To accelerate forward the nose goes down (negative pitch); to
// accelerate right the right side goes down (positive roll). Heading is from north, clockwise.
#pragma once

#include <stdint.h>

#include "gps.h"
#include "quad_types.h"

namespace nav {

// ---- GPS Kalman filter -------------------------------------------------------------------------
// Constant-velocity model per axis (north and east are independent and share one set of noise
// figures), state [position, velocity]. Acceleration is white noise of accel_sigma_m_s2, or,
// when the caller passes an earth-frame acceleration (the accelerometer rotated by the attitude,
// gravity removed), the model's input, and accel_sigma_m_s2 is then that estimate's error.
// Feed the acceleration when the navigator steers by this filter: without it the filter's
// bandwidth is about (q/R)^(1/4) = 0.45 rad/s, slower than the navigator's velocity loop, and
// the simulated hold wanders 9.6 m RMS instead of 4.1 m (navigator_test prints both).
// A receiver's fix is late: it is of its epoch, and reaches the loop after the receiver's output
// delay and the sentences' transmission (GGA ~0.15 s at 4800 baud, RMC's velocity up to ~0.9 s).
// update_position() takes that age and compares the fix with where the filter was then;
// update_fix_velocity() compares the epoch's velocity with the filter's velocity then (now, less
// the acceleration input since). The velocity matters: the acceleration input is the attitude
// estimate's, and in a manoeuvre that is short of the true tilt (0.69 x the true acceleration in
// quad-sitl's mission), which positions once a second at 5 m sigma correct only slowly
// (docs/flight-test.md).
struct KalmanConfig {
  float position_sigma_m = 5.0f;    // per axis: the EM-406a's 5 m (WAAS on)
  float velocity_sigma_m_s = 0.5f;  // for update_velocity() from RMC/VTG speed and course
  float accel_sigma_m_s2 = 1.0f;    // process noise (continuous white acceleration)
  float initial_velocity_sigma_m_s = 5.0f;
  float gate_sigmas = 5.0f;    // a position innovation beyond this is rejected ...
  uint8_t max_rejections = 5;  // ... unless it is the this-many'th in a row: then restart
};

class GpsKalman {
 public:
  enum class Result : uint8_t { kInitialized, kAccepted, kRejected, kRestarted };

  explicit GpsKalman(const KalmanConfig& config = KalmanConfig()) : config_(config) {}
  void configure(const KalmanConfig& config) { config_ = config; }
  const KalmanConfig& config() const { return config_; }
  void reset() {
    initialized_ = false;
    rejections_ = 0;
  }
  bool initialized() const { return initialized_; }

  // Advances by dt_s (ignored unless 0 < dt_s <= 10 s). Cheap enough for every loop iteration.
  void predict(float dt_s, float accel_north_m_s2 = 0.0f, float accel_east_m_s2 = 0.0f);
  // A position fix in the local frame, age_s after its epoch (0 <= age_s <= 2 s, else taken as
  // 0): measured against the filter's position then, pos - vel * age_s (H = [1, -age_s]). The
  // first one initializes the filter. Non-finite input is rejected without touching the state.
  Result update_position(float north_m, float east_m, float age_s = 0.0f);
  // Ground velocity of now (speed * cos/sin of the course). Ignored until initialized.
  Result update_velocity(float north_m_s, float east_m_s);
  // Ground velocity of the last position fix's epoch (RMC after GGA of the same second): measured
  // against the filter's velocity then, the velocity now less the acceleration input since the
  // epoch. Ignored until initialized.
  Result update_fix_velocity(float north_m_s, float east_m_s);

  float north_m() const { return n_.pos; }
  float east_m() const { return e_.pos; }
  float north_m_s() const { return n_.vel; }
  float east_m_s() const { return e_.vel; }
  // Per axis. Both axes see the same model and the same updates, so they share one covariance.
  float position_variance_m2() const { return p00_; }
  float covariance_m2_s() const { return p01_; }
  float velocity_variance_m2_s2() const { return p11_; }
  uint8_t consecutive_rejections() const { return rejections_; }
  uint16_t total_rejections() const { return total_rejections_; }

  struct Axis {
    float pos;
    float vel;
  };

 private:
  void initialize(float north_m, float east_m);
  // The measurement update both sensors share. A fix measures one state of each axis (position
  // or velocity); c0, c1 is P's column for that state ((p00, p01) or (p01, p11)), r its noise
  // variance, in_n/in_e the innovations. False (nothing changed) when the innovation is outside
  // the gate; otherwise K = c / (c_measured + r), x += K in, P -= K c'.
  bool measure(float c0, float c1, float c_measured, float r, float in_n, float in_e);

  KalmanConfig config_;
  Axis n_ = {0, 0};
  Axis e_ = {0, 0};
  float p00_ = 0, p01_ = 0, p11_ = 0;                // covariance [[p00, p01], [p01, p11]], m and m/s
  float accel_n_m_s2_ = 0, accel_e_m_s2_ = 0;        // the last acceleration input
  float since_fix_n_m_s_ = 0, since_fix_e_m_s_ = 0;  // velocity change since the last fix's epoch
  bool initialized_ = false;
  uint8_t rejections_ = 0;
  uint16_t total_rejections_ = 0;
};

// ---- mission -----------------------------------------------------------------------------------
struct Waypoint {
  gps::Location position;
  float alt_m;                // for the altitude controller (the navigator only passes it on)
  float acceptance_radius_m;  // reached when the horizontal distance is below this
};

class Mission {
 public:
  static constexpr uint8_t kMaxWaypoints = 8;  // 16 bytes each
  // False (and nothing added) if full, or the waypoint is not a valid position or radius.
  bool add(const Waypoint& waypoint);
  void clear() { count_ = 0; }
  uint8_t count() const { return count_; }
  const Waypoint& at(uint8_t index) const { return items_[index < count_ ? index : 0]; }

 private:
  Waypoint items_[kMaxWaypoints];
  uint8_t count_ = 0;
};

// ---- navigator ---------------------------------------------------------------------------------
constexpr float kMinReachFraction = 0.2f;  // of the acceptance radius, whatever the margin

struct NavConfig {
  float position_gain_1_s = 0.5f;       // speed demand per metre, close to the target
  float max_speed_m_s = 3.0f;           // horizontal speed limit
  float max_accel_m_s2 = 1.5f;          // braking: beyond accel/gain^2 the demand is sqrt(2 a d)
  float velocity_gain_1_s = 1.5f;       // acceleration demand per m/s of velocity error
  float velocity_integral_1_s2 = 0.3f;  // integral of the velocity error (wind, trim)
  float max_integral_m_s2 = 1.0f;
  float max_tilt_rad = 0.2618f;        // 15 deg: limit of the roll/pitch setpoints
  float yaw_gain_1_s = 1.0f;           // yaw rate per radian of heading error
  float max_yaw_rate_rad_s = 0.5236f;  // 30 deg/s
  float declination_rad = 0.0f;        // true heading = compass (magnetic) heading + this
  bool face_waypoint = true;           // turn the nose towards the waypoint in a mission
  float face_min_distance_m = 3.0f;    // closer than this the bearing is noise: stop turning
  // A waypoint is reached when the estimate is within its acceptance radius less this margin (at
  // least kMinReachFraction of the radius): the GPS's slowly wandering error is in the estimate
  // too, so an estimate at the radius puts the craft anywhere within the radius +- that error.
  // 2.4 m: twice the estimate's RMS error in quad-sitl's mission (1.2-1.3 m; docs/flight-test.md).
  float reach_margin_m = 2.4f;
  float gravity_m_s2 = 9.80665f;
};

enum class Mode : uint8_t { kIdle, kMission, kHold };

struct NavInput {
  float north_m;  // estimated position and velocity (GpsKalman) in the local frame
  float east_m;
  float north_m_s;
  float east_m_s;
  float heading_rad;    // compass heading from north (quad::AttitudeState::yaw_rad)
  bool position_valid;  // false: fix lost or stale, the navigator lets go (level, no yaw)
};

struct NavOutput {
  float roll_rad;  // angle setpoints for the attitude loop
  float pitch_rad;
  float yaw_rate_rad_s;
  float target_alt_m;       // the waypoint's altitude, for an altitude controller
  float distance_m;         // to the target
  float bearing_rad;        // to the target, from true north, (-pi, pi]
  float heading_error_rad;  // bearing - true heading, (-pi, pi]
  float speed_demand_m_s;
  uint8_t waypoint;   // index of the active waypoint
  bool steering;      // false: idle, or no valid position (setpoints are level)
  bool mission_done;  // the last waypoint was reached; holding there
};

class Navigator {
 public:
  explicit Navigator(const NavConfig& config = NavConfig()) { configure(config); }
  void configure(const NavConfig& config);
  const NavConfig& config() const { return config_; }

  // Flies the mission from waypoint 0. The mission and frame are read (not copied) on every
  // waypoint change, so they must outlive the flight. False if the mission is empty or the
  // frame has no origin.
  bool start_mission(const Mission& mission, const gps::LocalFrame& frame);
  // Holds a point of the local frame (typically the current estimate).
  void hold(float north_m, float east_m, float alt_m);
  void stop();  // idle: level setpoints

  NavOutput update(const NavInput& in, float dt_s);

  Mode mode() const { return mode_; }
  uint8_t waypoint() const { return index_; }
  float target_north_m() const { return target_n_; }
  float target_east_m() const { return target_e_; }

 private:
  void activate(uint8_t index);

  NavConfig config_;
  float max_horizontal_accel_m_s2_ = 0;  // g tan(max_tilt)
  const Mission* mission_ = nullptr;
  const gps::LocalFrame* frame_ = nullptr;
  Mode mode_ = Mode::kIdle;
  uint8_t index_ = 0;
  bool done_ = false;
  float target_n_ = 0, target_e_ = 0, target_alt_m_ = 0, radius_m_ = 0;
  float integral_n_ = 0, integral_e_ = 0;
};

// Writes the navigator's roll, pitch and yaw-rate setpoints; the collective stays the pilot's
// (or the altitude controller's). Does nothing unless the output is steering.
void apply(const NavOutput& out, quad::Setpoints& setpoints);

// Speed demand for a distance: gain * d near the target, sqrt(2 a (d - a / (2 gain^2))) beyond
// d = a / gain^2 (where both have the same value and slope), at most max_speed.
float speed_demand_m_s(float distance_m, float gain_1_s, float max_accel_m_s2, float max_speed_m_s);

// Angle wrapped into (-pi, pi].
float wrap_pi(float angle_rad);

}  // namespace nav
