// SPDX-License-Identifier: BSD-3-Clause
// safety.h - arming and failsafe as a transition table over named condition flags
// (Crazyflie's supervisor), with arming refusals reported as a bitmask of named reasons
// (Betaflight's armingDisableFlags).
//
// The paper's receiver has no separate arm switch: channel 6 is its kill switch, which "turns
// off the closed loop for safe ground handling". Here it is also how the craft is armed:
// releasing the kill switch (kill -> run) is an arm request, granted only if every arming
// condition holds; moving it back to kill stops the motors at once, in any state. A switch
// already in "run" at power-up arms nothing: it must be cycled (no surprise starts).
//
// RC link loss while armed (receiver.h decides what loss is): if the throttle was low the craft
// is on the ground, so disarm at once; otherwise stage 1 holds level attitude at the last
// collective for 1 s (a short dropout rides through), then stage 2 holds level at a descent
// collective for up to 20 s and disarms. A link back for 0.5 s returns control to the pilot.
// With a valid height estimate (kHeightValid) the two stages fly the vertical loops instead:
// stage 1 holds the height (climb rate 0), stage 2 descends at descent_rate_m_s (ArduCopter
// LAND_SPEED 50 cm/s) for up to controlled_descend_ms and ends when the landing detector says
// kTouchdown (disarm on the ground). The fixed descent collective stays the fallback whenever the
// estimate is invalid; descend_ms then counts the time flown on it.
// After a failsafe disarm the switch must be cycled to arm again (no automatic re-arm).
// Numbers: Betaflight stage 1 1.5 s, recovery 0.5 s; MultiWii 1 s then 20 s (anchors, B1, B10).
//
// The same two stages serve the loss of channel 6 alone (the craft can no longer be killed:
// land), and recovery needs both the sticks and channel 6 back. Causes that do not come back by
// themselves go straight to stage 2 and latch until disarmed: the gyro or accelerometer lost
// (level as well as what is left allows, descend, disarm), and the pack critically low.
// Any of these on the ground (throttle low) disarms at once.
// Disarm also after a tumble, tilt beyond tumble_tilt_rad for tumble_ms (Crazyflie's
// supervisor: more than 60 deg, i.e. body z below 0.5 g, for 1 s), and after landing, throttle
// at the bottom for landed_ms while armed (Betaflight auto_disarm_delay 5 s; ArduCopter's
// DISARM_DELAY defaults to 10 s: the shorter, since a propped craft idling unattended is the
// hazard).
//
// Also here: the reset record the loop keeps in RAM the start-up code leaves alone (to tell a
// watchdog reset from a power-on through a bootloader that clears MCUSR, and to come back armed
// after a watchdog reset in flight), and which source flies (setpoint arbitration).
#pragma once

#include <stdint.h>

#include "quad_types.h"

namespace safety {

enum class State : uint8_t { kDisarmed, kArmed, kFailsafeHold, kFailsafeDescend, kCount };

// What the firmware observed this iteration.
enum Condition : uint32_t {
  kRcLinkOk = 1ul << 0,
  kKillSwitchOn = 1ul << 1,  // channel 6 in the kill position (from its own valid pulses)
  kArmRequest = 1ul << 2,    // kill -> run observed with the link up (receiver::KillSwitch)
  kThrottleLow = 1ul << 3,
  kAttitudeLevel = 1ul << 4,  // tilt below the arming limit (25 deg)
  kImuHealthy = 1ul << 5,     // gyro and accelerometer answering
  kGyroCalibrated = 1ul << 6,
  kBootSettled = 1ul << 7,       // start-up grace period over (sensors warm, ESCs armed)
  kLoopHealthy = 1ul << 8,       // the main loop is keeping its period
  kMotorOutputOk = 1ul << 9,     // ESC outputs initialised
  kKillChannelOk = 1ul << 10,    // channel 6 itself alive (receiver alive mask)
  kBatteryOk = 1ul << 11,        // pack above the warning level
  kBatteryCritical = 1ul << 15,  // pack below the critical level for the sustain time (battery.h)
  kTumbleTilt = 1ul << 16,       // tilt beyond the tumble limit now (tilt_beyond())
  kHeightValid = 1ul << 20,      // the vertical estimate (libs/altitude) is valid: descend on it
  kTouchdown = 1ul << 21,        // the landing detector (libs/altitude) says on the ground
  // Derived by the Supervisor from its own timers, not by the caller:
  kHoldExpired = 1ul << 12,      // stage 1 over
  kDescendExpired = 1ul << 13,   // stage 2 over
  kRcRecovered = 1ul << 14,      // link and channel 6 continuously ok for the recovery time
  kTumbled = 1ul << 17,          // kTumbleTilt for tumble_ms
  kLanded = 1ul << 18,           // armed (pilot flying) with the throttle low for landed_ms
  kFailsafeLatched = 1ul << 19,  // the failsafe's cause does not recover (sensor, battery)
  // Field calibration (libs/calibration): "not calibrated" where it matters. (Bits 20 and 21
  // are main's kHeightValid and kTouchdown, libs/altitude.)
  kAccelCalibrated = 1ul << 22,  // level or six-position done (or not required, config.h)
  kEscCalibrated = 1ul << 23,    // the ESCs were taught the throttle range (or not required)
  kNotCalibrating = 1ul << 24,   // no calibration procedure running (the ESC one drives the motors)
};
constexpr uint32_t kDerivedConditions =
    kHoldExpired | kDescendExpired | kRcRecovered | kTumbled | kLanded | kFailsafeLatched;

// Everything arming needs; each missing one is a refusal reason.
constexpr uint32_t kArmingConditions = kRcLinkOk | kThrottleLow | kAttitudeLevel | kImuHealthy | kGyroCalibrated |
                                       kBootSettled | kLoopHealthy | kMotorOutputOk | kKillChannelOk | kBatteryOk |
                                       kAccelCalibrated | kEscCalibrated | kNotCalibrating;

// Why the last transition happened (and, in a failsafe, its cause).
enum class Reason : uint8_t {
  kNone,
  kArmed,  // the pilot's arm request
  kKillSwitch,
  kTumble,
  kLanded,
  kRcLinkLost,
  kKillChannelLost,
  kImuLost,
  kBatteryCritical,
  kRecovered,  // failsafe over, the pilot has it again
  kHoldExpired,
  kDescendExpired,   // stage 2 over: disarmed "on the ground"
  kWatchdogRestore,  // armed again from the reset record
};
// "kill-switch", "rc-link-lost", "kill-channel-lost", "imu-lost", "battery-critical", ... in
// program memory.
const char* reason_name(Reason reason);

struct Transition {
  uint8_t from_mask;  // bit per State
  State to;
  Reason why;
  uint32_t all_of;   // every flag set
  uint32_t none_of;  // no flag set
};

// The first transition of `table` that applies to (state, conditions), or null. Pure.
const Transition* find_transition(const Transition* table, uint8_t count, State state, uint32_t conditions);
// The table the Supervisor uses, in priority order (in program memory on the AVR: read it there
// with memcpy_P; on the host a plain array).
const Transition* transitions(uint8_t* count);

// Refusal reasons: the arming conditions not met (0 = nothing blocks arming).
inline uint32_t arming_blockers(uint32_t conditions) { return kArmingConditions & ~conditions; }
// One Condition bit named as a refusal reason ("rc-link-lost", "throttle-not-low", ...), in
// program memory.
const char* refusal_name(uint32_t bit);

// The body z axis's component along the vertical, cos roll * cos pitch (1 level, 0 on its side,
// negative upside down); tilt_beyond(): the tilt from the vertical is beyond limit_rad. The
// arming and tumble conditions both use it.
float body_z_up(float roll_rad, float pitch_rad);
bool tilt_beyond(float roll_rad, float pitch_rad, float limit_rad);

// What the firmware measured this iteration, as values; conditions() turns them into flags.
struct Observations {
  bool rc_link_ok;
  bool kill_channel_ok;
  bool kill;            // receiver::KillSwitchOutput::kill
  bool arm_request;     // receiver::KillSwitchOutput::arm_request
  float collective;     // the pilot's throttle as collective 0..1
  bool attitude_valid;  // the estimator is running
  float roll_rad, pitch_rad;
  uint8_t imu_healthy;   // quad::SensorBit
  bool gyro_calibrated;  // bias known (calibrated, or restored)
  uint32_t since_boot_ms;
  bool loop_healthy;
  bool motor_output_ok;
  bool battery_ok;                // battery::Monitor::ok_to_arm()
  bool battery_critical;          // battery::Monitor::critical()
  bool accel_calibrated = false;  // calibration::accel_ready()
  bool esc_calibrated = false;    // calibration::esc_ready()
  bool calibrating = false;       // calibration::Session::active()
  bool height_valid = false;      // altitude::VerticalEstimator::valid()
  bool touchdown = false;         // altitude::LandDetector::landed()
};
struct Limits {
  float throttle_low_collective;
  float cos_arm_max_tilt;  // the tilt limits as the body z component of gravity (cosines)
  float cos_tumble_tilt;
  uint16_t boot_settle_ms;
};
// Limits from angles (computed once: cosf costs ~2k cycles on the AVR).
Limits make_limits(float throttle_low_collective, float arm_max_tilt_rad, float tumble_tilt_rad,
                   uint16_t boot_settle_ms);
// The Condition flags of one iteration. Pure.
uint32_t conditions(const Observations& o, const Limits& limits);

struct Config {
  uint16_t hold_ms = 1000;
  uint16_t descend_ms = 20000;
  uint16_t recovery_ms = 500;
  float descent_collective = 0.35f;  // a little below hover for the default airframe (0 .. 1)
  // With a valid height estimate: the descent's climb rate (ArduCopter LAND_SPEED 50 cm/s), its
  // time limit (60 s: 30 m at 0.5 m/s), and how far below the learnt hover the collective's
  // feed-forward sits (so a law without a vertical loop still sinks on it).
  float descent_rate_m_s = 0.5f;
  uint16_t controlled_descend_ms = 60000;
  float descent_margin = 0.03f;
  uint16_t tumble_ms = 1000;
  uint16_t landed_ms = 5000;
  // After a restore (watchdog reset in flight), how long a link not yet seen is not yet a loss:
  // the receiver needs a frame or two (22 ms each) to be heard again.
  uint16_t restore_grace_ms = 250;
};

class Supervisor {
 public:
  explicit Supervisor(const Config& config = Config()) : config_(config) {}

  // conditions: the observed flags (Condition, caller side); pilot_collective: the throttle
  // stick as collective 0..1 (remembered while the link is good, held in stage 1); dt_ms since
  // the last update. Returns the new state.
  State update(uint32_t conditions, float pilot_collective, uint16_t dt_ms);

  // After a watchdog reset in flight (resume_armed() said so): armed at once, holding level at
  // `collective` until the link is heard again (at most restore_grace_ms, then the usual link
  // failsafe). No arming conditions: they held when the craft armed before the reset. A latched
  // failsafe in progress (IMU or pack, `failsafe`) goes on: stage 2 again.
  void restore_armed(float collective, Reason failsafe = Reason::kNone);

  State state() const { return state_; }
  bool armed() const { return state_ != State::kDisarmed; }
  bool in_failsafe() const { return state_ == State::kFailsafeHold || state_ == State::kFailsafeDescend; }
  // Reasons the last arm request was refused (0 if none was refused).
  uint32_t last_refusal() const { return last_refusal_; }
  uint16_t refusals() const { return refusals_; }
  uint16_t failsafes() const { return failsafes_; }
  // Why the last transition happened; in a failsafe, what started it.
  Reason last_reason() const { return last_reason_; }
  Reason failsafe_reason() const { return in_failsafe() ? failsafe_reason_ : Reason::kNone; }
  // The pilot's collective while the link was last good (what a restore would hold).
  float good_collective() const { return good_collective_; }

  // Replaces the pilot's setpoints while in failsafe: level, no yaw rate, and the stage's
  // collective. `pilot` is what the sticks say; returns what the control law should get.
  quad::Setpoints apply(const quad::Setpoints& pilot) const { return apply(pilot, false, 0.0f); }
  // The same with the vertical estimate: valid (kHeightValid) and the learnt hover collective
  // make the stages fly climb-rate setpoints (VerticalMode::kClimbRate) instead of a collective.
  quad::Setpoints apply(const quad::Setpoints& pilot, bool height_valid, float hover_collective) const;

 private:
  Config config_;
  State state_ = State::kDisarmed;
  uint32_t in_state_ms_ = 0;
  uint32_t link_ok_ms_ = 0;
  uint16_t tilt_ms_ = 0;
  uint16_t throttle_low_ms_ = 0;
  uint16_t restore_ms_ = 0;    // > 0: restored, link not yet heard
  uint16_t fallback_ms_ = 0;   // in stage 2 without a valid height estimate
  float good_collective_ = 0;  // the pilot's collective while the link was last good
  float hold_collective_ = 0;  // what stage 1 holds
  uint32_t last_refusal_ = 0;
  uint16_t refusals_ = 0;
  uint16_t failsafes_ = 0;
  Reason last_reason_ = Reason::kNone;
  Reason failsafe_reason_ = Reason::kNone;
};

// ---- setpoint arbitration: who flies -------------------------------------------------------------
enum class Source : uint8_t { kNone, kPilot, kFailsafe, kScript, kNavigator };
// disarmed: nobody; failsafe: the supervisor; a mission whose navigator is steering: the
// navigator; a running chirp/doublet: the script (added to the pilot's setpoints); else the pilot.
Source setpoint_source(State state, bool script_running, bool navigator_steering);
// Whether the programmed script may run (start or go on): only in normal armed flight, and a
// mission only with compass and barometer healthy (quad::SensorBit): without them it is aborted
// and the craft degrades to stabilize (the pilot's angle mode).
bool script_allowed(State state, bool mission, uint8_t healthy_sensors);
// Sensors lost: those healthy before and not now (quad::SensorBit).
inline uint8_t sensors_lost(uint8_t ever_healthy, uint8_t healthy) { return (uint8_t)(ever_healthy & ~healthy); }

// ---- the reset record ---------------------------------------------------------------------------
// Kept in RAM that the start-up code does not clear (hal::system::retained_ram()), refreshed by
// the loop every iteration. After a power-on that RAM is garbage, so an intact record (magic and
// CRC) means the RAM survived: a watchdog, brown-out or external reset.
struct ResetRecord {
  uint16_t magic;
  uint16_t sequence;            // iterations since start-up (wraps): it is alive
  uint8_t state;                // safety::State at the last refresh
  uint8_t flying;               // armed with the collective above the throttle-low limit
  uint8_t watchdog_recoveries;  // restores since the last power-on
  uint8_t failsafe_reason;      // safety::Reason of a failsafe in progress (kNone if none)
  float collective;             // the pilot's collective at the last refresh
  quad::Vec3f gyro_bias_rad_s;  // so a restore needs no calibration
  uint16_t crc;                 // CRC-16/CCITT over everything before it
};
constexpr uint16_t kResetRecordMagic = 0x51FC;
void seal(ResetRecord& record);          // sets magic and crc
bool intact(const ResetRecord& record);  // magic and crc match

enum class ResetKind : uint8_t { kPowerOn, kWatchdog, kBrownOut, kExternal, kWarm };
// mcusr: hal::system::reset_cause() (the HAL adds the watchdog bit its interrupt left behind;
// through the Mega's bootloader MCUSR itself reads 0). kWarm: the RAM survived but nothing says
// why (a brown-out or the reset button through the bootloader).
ResetKind classify_reset(uint8_t mcusr, bool record_intact);
const char* reset_kind_name(ResetKind kind);  // "power-on", "watchdog", ..., "brown-out/external"
// Come back armed: only after a watchdog reset, from an intact record that says armed and flying.
bool resume_armed(ResetKind kind, const ResetRecord& record);
// What start-up takes from the record found in retained RAM (`saved`, possibly garbage).
struct Recall {
  ResetKind kind;
  bool resume;                  // come back armed (resume_armed())
  uint8_t watchdog_recoveries;  // carried over from an intact record, +1 when resuming
  float collective;             // to hold while resuming (else 0)
  Reason failsafe_reason;       // a failsafe in progress when the reset came
  quad::Vec3f gyro_bias_rad_s;  // the saved bias when resuming (else zero: calibrate)
};
Recall recall(const ResetRecord& saved, uint8_t mcusr);
// Every iteration: the record of this one. "Flying" is armed with the commanded collective at or
// above throttle_low_collective (idling on the ground is not worth coming back armed for).
void refresh(ResetRecord& record, State state, Reason failsafe_reason, float collective, float throttle_low_collective,
             const quad::Vec3f& gyro_bias_rad_s);

}  // namespace safety
