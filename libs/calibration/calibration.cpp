// SPDX-License-Identifier: BSD-3-Clause
// The record, applying it, gestures, console commands and names.
#include "calibration.h"

#include <math.h>
#include <string.h>

#include "hal/progmem.h"

namespace calibration {

Calibration defaults(const stick_mapping::Config& sticks, uint16_t esc_min_us, uint16_t esc_max_us) {
  Calibration c;
  memset(&c, 0, sizeof c);
  c.accel_scale = {1, 1, 1};
  c.level_up = {0, 0, -1};
  c.soft_iron[0] = c.soft_iron[3] = c.soft_iron[5] = 1.0f;
  const stick_mapping::ChannelCalibration* ch[4] = {&sticks.throttle, &sticks.roll, &sticks.pitch, &sticks.yaw};
  for (uint8_t i = 0; i < 4; ++i) c.rc[i] = {ch[i]->min_us, ch[i]->center_us, ch[i]->max_us};
  for (uint8_t i = 4; i < quad::kReceiverChannels; ++i) c.rc[i] = {1000, 1500, 2000};
  c.esc_min_us = esc_min_us;
  c.esc_max_us = esc_max_us;
  return c;
}

Calibration ideal_board(const stick_mapping::Config& sticks, uint16_t esc_min_us, uint16_t esc_max_us) {
  Calibration c = defaults(sticks, esc_min_us, esc_max_us);
  c.done = kDoneLevel | kDoneEsc;
  return c;
}

bool accel_ready(const Calibration& c, bool need) { return !need || (c.done & (kDoneLevel | kDoneSixPosition)); }
bool esc_ready(const Calibration& c, bool need) { return !need || (c.done & kDoneEsc); }

stick_mapping::Config stick_config(const Calibration& c, const stick_mapping::Config& base) {
  stick_mapping::Config s = base;
  if (!(c.done & kDoneTransmitter)) return s;
  stick_mapping::ChannelCalibration* ch[4] = {&s.throttle, &s.roll, &s.pitch, &s.yaw};
  for (uint8_t i = 0; i < 4; ++i) {
    ch[i]->min_us = c.rc[i].min_us;
    ch[i]->max_us = c.rc[i].max_us;
    if (i != stick_mapping::kThrottleChannel) ch[i]->center_us = c.rc[i].center_us;
  }
  return s;
}

receiver::Config receiver_config(const Calibration& c, const receiver::Config& base) {
  receiver::Config r = base;
  if (!(c.done & kDoneTransmitter)) return r;
  for (const ChannelRange& ch : c.rc) {
    if (ch.min_us < r.min_valid_us + kValidMargin_us) r.min_valid_us = (uint16_t)(ch.min_us - kValidMargin_us);
    if (ch.max_us + kValidMargin_us > r.max_valid_us) r.max_valid_us = (uint16_t)(ch.max_us + kValidMargin_us);
  }
  const ChannelRange& throttle = c.rc[receiver::kThrottle];
  if (base.throttle_failsafe_us) r.throttle_failsafe_us = (uint16_t)(throttle.min_us - kThrottleFailsafeMargin_us);
  r.failsafe_us[receiver::kThrottle] = throttle.min_us;
  for (uint8_t i = receiver::kRoll; i <= receiver::kYaw; ++i) r.failsafe_us[i] = c.rc[i].center_us;
  return r;
}

void trim_rotation(const quad::Vec3f& up, float r[9]) {
  // Rodrigues from u to t = (0, 0, -1): k = u x t, cos = u.t; R = I + [k] + [k]^2 / (1 + cos).
  const float n = sqrtf(up.x * up.x + up.y * up.y + up.z * up.z);
  const float ux = up.x / n, uy = up.y / n, uz = up.z / n;
  const float kx = -uy, ky = ux;  // u x (0,0,-1) = (-uy, ux, 0)
  const float c = -uz;
  const float f = 1.0f / (1.0f + c);
  // [k] = [[0, -kz, ky], [kz, 0, -kx], [-ky, kx, 0]] with kz = 0.
  r[0] = 1.0f - f * ky * ky;
  r[1] = f * kx * ky;
  r[2] = ky;
  r[3] = f * kx * ky;
  r[4] = 1.0f - f * kx * kx;
  r[5] = -kx;
  r[6] = -ky;
  r[7] = kx;
  r[8] = 1.0f - f * (kx * kx + ky * ky);
}

void Corrector::configure(const Calibration& c) {
  c_ = &c;
  trimmed_ = (c.done & kDoneLevel) && (c.level_up.x != 0.0f || c.level_up.y != 0.0f) && c.level_up.z < 0.0f;
  if (trimmed_) trim_rotation(c.level_up, r_);
  const quad::Vec3f& o = c.accel_offset_m_s2;
  const quad::Vec3f& k = c.accel_scale;
  accel_identity_ = o.x == 0.0f && o.y == 0.0f && o.z == 0.0f && k.x == 1.0f && k.y == 1.0f && k.z == 1.0f;
  const quad::Vec3f& h = c.hard_iron_gauss;
  const float* w = c.soft_iron;
  mag_identity_ = h.x == 0.0f && h.y == 0.0f && h.z == 0.0f && w[0] == 1.0f && w[1] == 0.0f && w[2] == 0.0f &&
                  w[3] == 1.0f && w[4] == 0.0f && w[5] == 1.0f;
}

namespace {
quad::Vec3f rotate(const float r[9], const quad::Vec3f& v) {
  return {r[0] * v.x + r[1] * v.y + r[2] * v.z, r[3] * v.x + r[4] * v.y + r[5] * v.z,
          r[6] * v.x + r[7] * v.y + r[8] * v.z};
}
}  // namespace

void Corrector::apply(quad::ImuSample& s, uint8_t fresh) const {
  if (!c_) return;
  const Calibration& c = *c_;
  quad::Vec3f& a = s.accel_m_s2;
  if (!accel_identity_) {
    a = {(a.x - c.accel_offset_m_s2.x) * c.accel_scale.x, (a.y - c.accel_offset_m_s2.y) * c.accel_scale.y,
         (a.z - c.accel_offset_m_s2.z) * c.accel_scale.z};
  }
  const bool mag = (fresh & quad::kSensorMag) != 0;
  if (mag && !mag_identity_) {
    const float* w = c.soft_iron;
    const quad::Vec3f m = {s.mag_gauss.x - c.hard_iron_gauss.x, s.mag_gauss.y - c.hard_iron_gauss.y,
                           s.mag_gauss.z - c.hard_iron_gauss.z};
    s.mag_gauss = {w[0] * m.x + w[1] * m.y + w[2] * m.z, w[1] * m.x + w[3] * m.y + w[4] * m.z,
                   w[2] * m.x + w[4] * m.y + w[5] * m.z};
  }
  if (trimmed_) {
    a = rotate(r_, a);
    s.gyro_rad_s = rotate(r_, s.gyro_rad_s);
    if (mag) s.mag_gauss = rotate(r_, s.mag_gauss);
  }
}

bool plausible_stick(const ChannelRange& r, bool centred) {
  if (r.min_us < kMinPulse_us || r.max_us > kMaxPulse_us || r.max_us < r.min_us + kMinStickRange_us) return false;
  if (!centred) return true;
  const uint16_t quarter = (uint16_t)((r.max_us - r.min_us) / 4);
  return r.center_us >= r.min_us + quarter && r.center_us <= r.max_us - quarter;
}

// ---- gestures -------------------------------------------------------------------------------
Procedure gesture_of(const uint16_t* p) {
  const uint16_t thr = p[0], roll = p[1], pitch = p[2], yaw = p[3];
  if (pitch >= kStickLow_us || roll <= kStickLow_us || roll >= kStickHigh_us) return Procedure::kNone;
  const bool thr_low = thr<kStickLow_us, thr_high = thr> kStickHigh_us;
  const bool yaw_left = yaw<kStickLow_us, yaw_right = yaw> kStickHigh_us;
  if (thr_low && yaw_left) return Procedure::kLevel;
  if (thr_high && yaw_left) return Procedure::kSixPosition;
  if (thr_high && yaw_right) return Procedure::kCompass;
  if (thr_low && yaw_right) return Procedure::kTransmitter;
  return Procedure::kNone;
}

Procedure GestureDetector::update(const uint16_t* pulse_us, bool armed, bool kill_switch_on, bool rc_link,
                                  uint16_t dt_ms) {
  const bool allowed = !armed && kill_switch_on && rc_link;
  const Procedure now = allowed ? gesture_of(pulse_us) : Procedure::kNone;
  if (now != held_) {
    held_ = now;
    held_ms_ = 0;
    fired_ = false;
  }
  if (now == Procedure::kNone || fired_) return Procedure::kNone;
  held_ms_ = (uint16_t)(held_ms_ + dt_ms);
  if (held_ms_ < kGestureHold_ms) return Procedure::kNone;
  fired_ = true;
  return now;
}

// ---- console commands -----------------------------------------------------------------------
Command CommandReader::feed(uint8_t byte) {
  Command none = {CommandKind::kNone, Procedure::kNone, 0};
  if (byte == '\r' || byte == '\n') {
    const bool had = n_ > 0 && !overflow_;
    line_[n_] = 0;
    n_ = 0;
    overflow_ = false;
    return had ? parse_command(line_) : none;
  }
  if (n_ >= kMaxLine) {
    overflow_ = true;
    return none;
  }
  line_[n_++] = (char)byte;
  return none;
}

namespace {
// The next word of `s` after `pos` (skips spaces); its length.
uint8_t word(const char* s, uint8_t& pos) {
  while (s[pos] == ' ') ++pos;
  uint8_t n = 0;
  while (s[pos + n] && s[pos + n] != ' ') ++n;
  return n;
}
bool is(const char* s, uint8_t pos, uint8_t n, const char* progmem_word) {
  return strlen_P(progmem_word) == n && strncmp_P(s + pos, progmem_word, n) == 0;
}
// "-12.5", "3", "+0.25": digits with an optional sign and point, nothing else (no strtod:
// it costs 700 bytes of flash and errno's RAM).
bool parse_decimal(const char* s, uint8_t n, float& out) {
  uint8_t i = 0;
  bool negative = false;
  if (i < n && (s[i] == '-' || s[i] == '+')) negative = s[i++] == '-';
  float value = 0, scale = 1;
  bool digits = false, point = false;
  for (; i < n; ++i) {
    const char ch = s[i];
    if (ch == '.' && !point) {
      point = true;
    } else if (ch >= '0' && ch <= '9') {
      digits = true;
      if (point) {
        scale *= 0.1f;
        value += (float)(ch - '0') * scale;
      } else {
        value = value * 10.0f + (float)(ch - '0');
      }
    } else {
      return false;
    }
  }
  out = negative ? -value : value;
  return digits;
}
}  // namespace

Command parse_command(const char* line) {
  Command c = {CommandKind::kUnknown, Procedure::kNone, 0};
  uint8_t pos = 0;
  uint8_t n = word(line, pos);
  if (!is(line, pos, n, PSTR("cal"))) return c;
  pos = (uint8_t)(pos + n);
  n = word(line, pos);
  c.procedure = is(line, pos, n, PSTR("level"))     ? Procedure::kLevel
                : is(line, pos, n, PSTR("accel"))   ? Procedure::kSixPosition
                : is(line, pos, n, PSTR("compass")) ? Procedure::kCompass
                : is(line, pos, n, PSTR("rc"))      ? Procedure::kTransmitter
                : is(line, pos, n, PSTR("esc"))     ? Procedure::kEsc
                                                    : Procedure::kNone;
  if (c.procedure != Procedure::kNone) c.kind = CommandKind::kStart;
  if (is(line, pos, n, PSTR("confirm"))) c.kind = CommandKind::kConfirm;
  if (is(line, pos, n, PSTR("done"))) c.kind = CommandKind::kDone;
  if (is(line, pos, n, PSTR("abort"))) c.kind = CommandKind::kAbort;
  if (is(line, pos, n, PSTR("show"))) c.kind = CommandKind::kShow;
  if (is(line, pos, n, PSTR("decl"))) {
    pos = (uint8_t)(pos + n);
    n = word(line, pos);
    float deg;
    if (!parse_decimal(line + pos, n, deg) || !(fabsf(deg) <= 180.0f)) return c;
    c.kind = CommandKind::kDeclination;
    c.value = deg * 0.01745329252f;
    return c;
  }
  if (c.kind != CommandKind::kUnknown) {
    pos = (uint8_t)(pos + n);
    if (word(line, pos) != 0) c.kind = CommandKind::kUnknown;  // trailing words
  }
  return c;
}

// ---- names ----------------------------------------------------------------------------------
// Name tables in program memory (progmem_name(), hal/progmem.h).
namespace {
#define QUAD_NAME(id, text) const char id[] PROGMEM = text;
QUAD_NAME(kPNone, "none")
QUAD_NAME(kPLevel, "level")
QUAD_NAME(kPAccel, "accel")
QUAD_NAME(kPCompass, "compass")
QUAD_NAME(kPRc, "rc")
QUAD_NAME(kPEsc, "esc")
const char* const kProcedureNames[] PROGMEM = {kPNone, kPLevel, kPAccel, kPCompass, kPRc, kPEsc};

QUAD_NAME(kFNone, "none")
QUAD_NAME(kFImplausible, "implausible")
QUAD_NAME(kFPoorFit, "poor-fit")
QUAD_NAME(kFCoverage, "too-little-coverage")
QUAD_NAME(kFTooFew, "too-few-samples")
QUAD_NAME(kFMoved, "moved")
QUAD_NAME(kFNotLevel, "not-level")
const char* const kFailureNames[] PROGMEM = {kFNone,   kFImplausible, kFPoorFit, kFCoverage,
                                             kFTooFew, kFMoved,       kFNotLevel};

QUAD_NAME(kMStarted, "started")
QUAD_NAME(kMArmed, "refused: armed")
QUAD_NAME(kMThrottle, "refused: throttle up")
QUAD_NAME(kMBusy, "refused: another calibration runs")
QUAD_NAME(kMNoSensor, "refused: sensor missing")
QUAD_NAME(kMHold, "hold still")
QUAD_NAME(kMMoved, "moved, hold still")
QUAD_NAME(kMFace, "face captured")
QUAD_NAME(kMFaceAgain, "face already done, turn to another")
QUAD_NAME(kMCoverage, "coverage")
QUAD_NAME(kMCentres, "centres taken")
QUAD_NAME(kMSticks, "move every stick to both ends, then centre, throttle down")
QUAD_NAME(kMProps, "REMOVE THE PROPELLERS, unplug the battery, channel 6 to run, then 'cal confirm' (30 s)")
QUAD_NAME(kMMax, "max out: connect the battery, after the beeps 'cal confirm' (60 s)")
QUAD_NAME(kMMin, "min out")
QUAD_NAME(kMDone, "done, saved")
QUAD_NAME(kMFailed, "failed")
QUAD_NAME(kMTimedOut, "timed out")
QUAD_NAME(kMAborted, "aborted")
QUAD_NAME(kMNotRunning, "nothing running")
QUAD_NAME(kMDecl, "declination set, saved")
QUAD_NAME(kMNoRadio, "refused: radio or channel 6 not seen")
QUAD_NAME(kMKillOn, "channel 6 in kill: set it to run, then 'cal confirm'")
QUAD_NAME(kMNoMemory, "refused: the log's card is behind, try again")

QUAD_NAME(kSArmed, "armed")
QUAD_NAME(kSThrottle, "throttle-up")
QUAD_NAME(kSRadio, "radio-lost")
QUAD_NAME(kSKillChannel, "kill-channel-lost")
QUAD_NAME(kSKill, "kill-switch")
#undef QUAD_NAME
const char* const kMessageNames[] PROGMEM = {kMStarted, kMArmed,      kMThrottle,  kMBusy,     kMNoSensor, kMHold,
                                             kMMoved,   kMFace,       kMFaceAgain, kMCoverage, kMCentres,  kMSticks,
                                             kMProps,   kMMax,        kMMin,       kMDone,     kMFailed,   kMTimedOut,
                                             kMAborted, kMNotRunning, kMDecl,      kMNoRadio,  kMKillOn,   kMNoMemory};
const char* const kEscStopNames[] PROGMEM = {kSArmed, kSThrottle, kSRadio, kSKillChannel, kSKill};
static_assert(sizeof(kEscStopNames) / sizeof(kEscStopNames[0]) == 5, "one name per EscStop bit");
static_assert(sizeof(kMessageNames) / sizeof(kMessageNames[0]) == (uint8_t)Message::kCount, "one name per Message");
static_assert(sizeof(kFailureNames) / sizeof(kFailureNames[0]) == (uint8_t)Failure::kNotLevel + 1, "one per Failure");
static_assert(sizeof(kProcedureNames) / sizeof(kProcedureNames[0]) == (uint8_t)Procedure::kEsc + 1,
              "one per Procedure");

}  // namespace

const char* procedure_name(Procedure p) { return progmem_name(kProcedureNames, (uint8_t)p); }
const char* failure_name(Failure f) { return progmem_name(kFailureNames, (uint8_t)f); }
const char* message_name(Message m) { return progmem_name(kMessageNames, (uint8_t)m); }
const char* esc_stop_name(uint8_t bit) {
  uint8_t i = 0;
  while (i < 7 && !(bit & (1u << i))) ++i;
  return progmem_name(kEscStopNames, i);
}

}  // namespace calibration
