// SPDX-License-Identifier: BSD-3-Clause
#include "safety.h"

#include <math.h>
#include <stddef.h>

#include "hal/progmem.h"
#include "hal/system.h"

namespace safety {
namespace {

constexpr uint8_t bit(State s) { return (uint8_t)(1u << (uint8_t)s); }
constexpr uint8_t kArmed = bit(State::kArmed);
constexpr uint8_t kHold = bit(State::kFailsafeHold);
constexpr uint8_t kDescend = bit(State::kFailsafeDescend);
constexpr uint8_t kAnyArmed = kArmed | kHold | kDescend;

// Priority order: the first row that matches wins. In program memory (165 bytes of SRAM otherwise).
const Transition kTable[] PROGMEM = {
    // Kill first, everywhere, whenever channel 6's own pulses say so (whatever the sticks do).
    {kAnyArmed, State::kDisarmed, Reason::kKillSwitch, kKillSwitchOn, 0},
    {kAnyArmed, State::kDisarmed, Reason::kTumble, kTumbled, 0},
    {kArmed, State::kDisarmed, Reason::kLanded, kLanded, 0},
    // Any failsafe cause on the ground (throttle low): nothing to fly, stop.
    {kArmed, State::kDisarmed, Reason::kRcLinkLost, kThrottleLow, kRcLinkOk},
    {kArmed, State::kDisarmed, Reason::kKillChannelLost, kThrottleLow, kKillChannelOk},
    {kArmed, State::kDisarmed, Reason::kImuLost, kThrottleLow, kImuHealthy},
    {kArmed, State::kDisarmed, Reason::kBatteryCritical, kThrottleLow | kBatteryCritical, 0},
    // Causes that do not come back by themselves: straight to the descent, latched.
    {kArmed | kHold, State::kFailsafeDescend, Reason::kImuLost, 0, kImuHealthy},
    {kArmed | kHold, State::kFailsafeDescend, Reason::kBatteryCritical, kBatteryCritical, 0},
    // The radio may come back: hold first.
    {kArmed, State::kFailsafeHold, Reason::kRcLinkLost, 0, kRcLinkOk},
    {kArmed, State::kFailsafeHold, Reason::kKillChannelLost, 0, kKillChannelOk},
    {kHold | kDescend, State::kArmed, Reason::kRecovered, kRcRecovered, kKillSwitchOn | kFailsafeLatched},
    {kHold, State::kFailsafeDescend, Reason::kHoldExpired, kHoldExpired, 0},
    {kDescend, State::kDisarmed, Reason::kLanded, kTouchdown | kHeightValid, 0},
    {kDescend, State::kDisarmed, Reason::kDescendExpired, kDescendExpired, 0},
    {bit(State::kDisarmed), State::kArmed, Reason::kArmed, kArmRequest | kArmingConditions, kKillSwitchOn},
};
constexpr uint8_t kTableSize = sizeof(kTable) / sizeof(kTable[0]);

// find_transition() over kTable, reading one row at a time out of program memory into `row`.
const Transition* find_in_table(State state, uint32_t conditions, Transition& row) {
  for (uint8_t i = 0; i < kTableSize; ++i) {
    if (!(pgm_read_byte(&kTable[i].from_mask) & bit(state))) continue;  // most rows end here
    memcpy_P(&row, &kTable[i], sizeof row);
    if (find_transition(&row, 1, state, conditions)) return &row;
  }
  return nullptr;
}

bool latches(Reason r) { return r == Reason::kImuLost || r == Reason::kBatteryCritical; }

uint16_t add_ms(uint16_t t, uint16_t dt) { return t > (uint16_t)(0xFFFF - dt) ? 0xFFFF : (uint16_t)(t + dt); }

uint16_t crc16_ccitt(const uint8_t* p, uint8_t n) {
  uint16_t crc = 0xFFFF;
  while (n--) {
    crc ^= (uint16_t)(*p++ << 8);
    for (uint8_t b = 0; b < 8; ++b) crc = (crc & 0x8000) ? (uint16_t)((crc << 1) ^ 0x1021) : (uint16_t)(crc << 1);
  }
  return crc;
}

}  // namespace

const Transition* find_transition(const Transition* table, uint8_t count, State state, uint32_t conditions) {
  for (uint8_t i = 0; i < count; ++i) {
    const Transition& t = table[i];
    if (!(t.from_mask & bit(state))) continue;
    if ((conditions & t.all_of) != t.all_of) continue;
    if (conditions & t.none_of) continue;
    return &t;
  }
  return nullptr;
}

const Transition* transitions(uint8_t* count) {
  if (count) *count = kTableSize;
  return kTable;
}

const char* refusal_name(uint32_t b) {
  switch (b) {
    case kRcLinkOk: return PSTR("rc-link-lost");
    case kKillSwitchOn: return PSTR("kill-switch-on");
    case kArmRequest: return PSTR("arm-request");
    case kThrottleLow: return PSTR("throttle-not-low");
    case kAttitudeLevel: return PSTR("not-level");
    case kImuHealthy: return PSTR("imu-unhealthy");
    case kGyroCalibrated: return PSTR("gyro-calibrating");
    case kBootSettled: return PSTR("boot-grace");
    case kLoopHealthy: return PSTR("loop-overrun");
    case kMotorOutputOk: return PSTR("esc-output");
    case kKillChannelOk: return PSTR("kill-channel-lost");
    case kBatteryOk: return PSTR("battery-low");
    case kBatteryCritical: return PSTR("battery-critical");
    case kTumbleTilt: return PSTR("tumble-tilt");
    case kHoldExpired: return PSTR("hold-expired");
    case kDescendExpired: return PSTR("descend-expired");
    case kRcRecovered: return PSTR("rc-recovered");
    case kTumbled: return PSTR("tumbled");
    case kLanded: return PSTR("landed");
    case kFailsafeLatched: return PSTR("failsafe-latched");
    case kAccelCalibrated: return PSTR("accel-not-calibrated");
    case kEscCalibrated: return PSTR("esc-not-calibrated");
    case kNotCalibrating: return PSTR("calibrating");
    default: return PSTR("?");
  }
}

namespace {
// Name tables in program memory (a switch over PSTRs becomes a pointer table in SRAM).
const char kReasonNone[] PROGMEM = "none";
const char kReasonArmed[] PROGMEM = "armed";
const char kReasonKill[] PROGMEM = "kill-switch";
const char kReasonTumble[] PROGMEM = "tumble";
const char kReasonLanded[] PROGMEM = "landed";
const char kReasonRc[] PROGMEM = "rc-link-lost";
const char kReasonCh6[] PROGMEM = "kill-channel-lost";
const char kReasonImu[] PROGMEM = "imu-lost";
const char kReasonBattery[] PROGMEM = "battery-critical";
const char kReasonRecovered[] PROGMEM = "recovered";
const char kReasonHold[] PROGMEM = "hold-expired";
const char kReasonDescend[] PROGMEM = "descend-expired";
const char kReasonRestore[] PROGMEM = "watchdog-restore";
const char* const kReasonNames[] PROGMEM = {
    kReasonNone, kReasonArmed,   kReasonKill,      kReasonTumble, kReasonLanded,  kReasonRc,      kReasonCh6,
    kReasonImu,  kReasonBattery, kReasonRecovered, kReasonHold,   kReasonDescend, kReasonRestore,
};
static_assert(sizeof(kReasonNames) / sizeof(kReasonNames[0]) == (uint8_t)Reason::kWatchdogRestore + 1,
              "one name per Reason");
}  // namespace

const char* reason_name(Reason r) {
  const uint8_t i = (uint8_t)r;
  return i < sizeof(kReasonNames) / sizeof(kReasonNames[0]) ? (const char*)pgm_read_ptr(&kReasonNames[i]) : PSTR("?");
}

float body_z_up(float roll_rad, float pitch_rad) { return cosf(roll_rad) * cosf(pitch_rad); }

bool tilt_beyond(float roll_rad, float pitch_rad, float limit_rad) {
  return body_z_up(roll_rad, pitch_rad) < cosf(limit_rad);
}

Limits make_limits(float throttle_low_collective, float arm_max_tilt_rad, float tumble_tilt_rad,
                   uint16_t boot_settle_ms) {
  return Limits{throttle_low_collective, cosf(arm_max_tilt_rad), cosf(tumble_tilt_rad), boot_settle_ms};
}

uint32_t conditions(const Observations& o, const Limits& l) {
  uint32_t c = 0;
  if (o.rc_link_ok) c |= kRcLinkOk;
  if (o.kill_channel_ok) c |= kKillChannelOk;
  if (o.kill) c |= kKillSwitchOn;
  if (o.arm_request) c |= kArmRequest;
  if (o.collective < l.throttle_low_collective) c |= kThrottleLow;
  if (o.attitude_valid) {
    const float up = body_z_up(o.roll_rad, o.pitch_rad);
    if (up >= l.cos_arm_max_tilt) c |= kAttitudeLevel;
    if (up < l.cos_tumble_tilt) c |= kTumbleTilt;
  }
  const uint8_t flight_critical = quad::kSensorAccel | quad::kSensorGyro;
  if ((o.imu_healthy & flight_critical) == flight_critical) c |= kImuHealthy;
  if (o.gyro_calibrated) c |= kGyroCalibrated;
  if (o.since_boot_ms >= l.boot_settle_ms) c |= kBootSettled;
  if (o.loop_healthy) c |= kLoopHealthy;
  if (o.motor_output_ok) c |= kMotorOutputOk;
  if (o.battery_ok) c |= kBatteryOk;
  if (o.battery_critical) c |= kBatteryCritical;
  if (o.height_valid) c |= kHeightValid;
  if (o.touchdown) c |= kTouchdown;
  if (o.accel_calibrated) c |= kAccelCalibrated;
  if (o.esc_calibrated) c |= kEscCalibrated;
  if (!o.calibrating) c |= kNotCalibrating;
  return c;
}

State Supervisor::update(uint32_t conditions, float pilot_collective, uint16_t dt_ms) {
  in_state_ms_ += dt_ms;
  // Timer flags are the supervisor's own; a caller cannot set them.
  conditions &= ~kDerivedConditions;
  if (restore_ms_) {
    // Restored after a watchdog reset: the receiver is not heard yet. Until it is (or the grace
    // is over) the link counts as up and the craft holds what it was doing.
    if (conditions & kRcLinkOk) {
      restore_ms_ = 0;
    } else {
      restore_ms_ = dt_ms >= restore_ms_ ? 0 : (uint16_t)(restore_ms_ - dt_ms);
      conditions |= kRcLinkOk | kKillChannelOk;
      conditions &= ~(uint32_t)kThrottleLow;
      pilot_collective = good_collective_;
    }
  }
  const bool radio_ok = (conditions & (kRcLinkOk | kKillChannelOk)) == (kRcLinkOk | kKillChannelOk);
  if (radio_ok) {
    link_ok_ms_ += dt_ms;
  } else {
    link_ok_ms_ = 0;
  }
  if (conditions & kRcLinkOk) good_collective_ = pilot_collective;
  tilt_ms_ = (armed() && (conditions & kTumbleTilt)) ? add_ms(tilt_ms_, dt_ms) : 0;
  throttle_low_ms_ = (state_ == State::kArmed && (conditions & kThrottleLow)) ? add_ms(throttle_low_ms_, dt_ms) : 0;

  if (state_ == State::kFailsafeHold && in_state_ms_ >= config_.hold_ms) conditions |= kHoldExpired;
  fallback_ms_ = state_ != State::kFailsafeDescend ? 0
                 : (conditions & kHeightValid)     ? fallback_ms_
                                                   : add_ms(fallback_ms_, dt_ms);
  if (state_ == State::kFailsafeDescend &&
      (fallback_ms_ >= config_.descend_ms || in_state_ms_ >= config_.controlled_descend_ms)) {
    conditions |= kDescendExpired;
  }
  if (radio_ok && link_ok_ms_ >= config_.recovery_ms) conditions |= kRcRecovered;
  if (tilt_ms_ >= config_.tumble_ms) conditions |= kTumbled;
  if (throttle_low_ms_ >= config_.landed_ms) conditions |= kLanded;
  if (in_failsafe() && latches(failsafe_reason_)) conditions |= kFailsafeLatched;

  Transition row;
  const Transition* t = find_in_table(state_, conditions, row);
  if (!t) {
    if (state_ == State::kDisarmed && (conditions & kArmRequest)) {
      last_refusal_ = arming_blockers(conditions);
      if (conditions & kKillSwitchOn) last_refusal_ |= kKillSwitchOn;
      if (refusals_ != 0xFFFF) ++refusals_;
    }
    return state_;
  }
  const bool entering_failsafe = !in_failsafe() && (t->to == State::kFailsafeHold || t->to == State::kFailsafeDescend);
  if (entering_failsafe) {
    hold_collective_ = good_collective_;
    if (failsafes_ != 0xFFFF) ++failsafes_;
  }
  if (t->to == State::kFailsafeHold || t->to == State::kFailsafeDescend) {
    // A latching cause met in stage 1 takes over as the reason; stage 1 running out keeps it.
    if (entering_failsafe || latches(t->why)) failsafe_reason_ = t->why;
  } else {
    failsafe_reason_ = Reason::kNone;
  }
  if (t->to == State::kArmed && state_ == State::kDisarmed) last_refusal_ = 0;
  if (t->to == State::kDisarmed) restore_ms_ = 0;
  last_reason_ = t->why;
  state_ = t->to;
  in_state_ms_ = 0;
  throttle_low_ms_ = 0;
  return state_;
}

void Supervisor::restore_armed(float collective, Reason failsafe) {
  state_ = latches(failsafe) ? State::kFailsafeDescend : State::kArmed;
  in_state_ms_ = 0;
  link_ok_ms_ = 0;
  tilt_ms_ = throttle_low_ms_ = 0;
  good_collective_ = hold_collective_ = collective;
  restore_ms_ = config_.restore_grace_ms ? config_.restore_grace_ms : 1;
  last_reason_ = Reason::kWatchdogRestore;
  failsafe_reason_ = latches(failsafe) ? failsafe : Reason::kNone;
}

quad::Setpoints Supervisor::apply(const quad::Setpoints& pilot, bool height_valid, float hover_collective) const {
  quad::Setpoints sp = pilot;
  if (state_ == State::kFailsafeHold || state_ == State::kFailsafeDescend || restore_ms_) {
    sp.roll_rad = 0;
    sp.pitch_rad = 0;
    sp.yaw_rate_rad_s = 0;
    sp.roll_mode = sp.pitch_mode = quad::AxisMode::kAngle;  // level, whatever the pilot flew
    sp.yaw_mode = quad::AxisMode::kRate;
    sp.vertical_mode = quad::VerticalMode::kCollective;
    sp.collective = state_ == State::kFailsafeDescend ? config_.descent_collective : hold_collective_;
    if (state_ == State::kFailsafeDescend && hold_collective_ < sp.collective) {
      sp.collective = hold_collective_;  // never climb in a failsafe
    }
    if (height_valid && !restore_ms_) {
      sp.vertical_mode = quad::VerticalMode::kClimbRate;
      sp.climb_rate_m_s = state_ == State::kFailsafeDescend ? -config_.descent_rate_m_s : 0.0f;
      sp.collective = state_ == State::kFailsafeDescend ? hover_collective - config_.descent_margin : hover_collective;
    }
  } else if (state_ == State::kDisarmed) {
    sp.collective = 0;
  }
  return sp;
}

// ---- setpoint arbitration --------------------------------------------------------------------

Source setpoint_source(State state, bool script_running, bool navigator_steering) {
  if (state == State::kDisarmed) return Source::kNone;
  if (state != State::kArmed) return Source::kFailsafe;
  if (navigator_steering) return Source::kNavigator;
  return script_running ? Source::kScript : Source::kPilot;
}

bool script_allowed(State state, bool mission, uint8_t healthy_sensors) {
  if (state != State::kArmed) return false;
  const uint8_t nav_needs = quad::kSensorMag | quad::kSensorBaro;
  return !mission || (healthy_sensors & nav_needs) == nav_needs;
}

// ---- the reset record ------------------------------------------------------------------------

void seal(ResetRecord& r) {
  r.magic = kResetRecordMagic;
  r.crc = crc16_ccitt((const uint8_t*)&r, (uint8_t)offsetof(ResetRecord, crc));
}

bool intact(const ResetRecord& r) {
  return r.magic == kResetRecordMagic && r.crc == crc16_ccitt((const uint8_t*)&r, (uint8_t)offsetof(ResetRecord, crc));
}

ResetKind classify_reset(uint8_t mcusr, bool record_intact) {
  if (mcusr & hal::system::kResetWatchdog) return ResetKind::kWatchdog;
  if (mcusr & hal::system::kResetPowerOn) return ResetKind::kPowerOn;
  if (mcusr & hal::system::kResetBrownOut) return ResetKind::kBrownOut;
  if (mcusr & hal::system::kResetExternal) return ResetKind::kExternal;
  return record_intact ? ResetKind::kWarm : ResetKind::kPowerOn;
}

namespace {
const char kKindPowerOn[] PROGMEM = "power-on";
const char kKindWatchdog[] PROGMEM = "watchdog";
const char kKindBrownOut[] PROGMEM = "brown-out";
const char kKindExternal[] PROGMEM = "external";
const char kKindWarm[] PROGMEM = "brown-out/external";
const char* const kKindNames[] PROGMEM = {kKindPowerOn, kKindWatchdog, kKindBrownOut, kKindExternal, kKindWarm};
}  // namespace

const char* reset_kind_name(ResetKind k) {
  const uint8_t i = (uint8_t)k;
  return i < sizeof(kKindNames) / sizeof(kKindNames[0]) ? (const char*)pgm_read_ptr(&kKindNames[i]) : PSTR("?");
}

bool resume_armed(ResetKind kind, const ResetRecord& r) {
  return kind == ResetKind::kWatchdog && intact(r) && r.flying && r.state != (uint8_t)State::kDisarmed &&
         r.state < (uint8_t)State::kCount;
}

Recall recall(const ResetRecord& saved, uint8_t mcusr) {
  const bool ok = intact(saved);
  Recall r = {classify_reset(mcusr, ok), false, 0, 0.0f, Reason::kNone, {0, 0, 0}};
  r.resume = resume_armed(r.kind, saved);
  if (ok) r.watchdog_recoveries = saved.watchdog_recoveries;
  if (r.resume) {
    if (r.watchdog_recoveries != 0xFF) ++r.watchdog_recoveries;
    r.collective = saved.collective;
    r.gyro_bias_rad_s = saved.gyro_bias_rad_s;
    if (saved.failsafe_reason <= (uint8_t)Reason::kWatchdogRestore) r.failsafe_reason = (Reason)saved.failsafe_reason;
  }
  return r;
}

void refresh(ResetRecord& record, State state, Reason failsafe_reason, float collective, float throttle_low_collective,
             const quad::Vec3f& gyro_bias_rad_s) {
  ++record.sequence;
  record.state = (uint8_t)state;
  record.failsafe_reason = (uint8_t)failsafe_reason;
  record.flying = state != State::kDisarmed && collective >= throttle_low_collective;
  record.collective = collective;
  record.gyro_bias_rad_s = gyro_bias_rad_s;
  seal(record);
}

}  // namespace safety
