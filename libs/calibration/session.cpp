// SPDX-License-Identifier: BSD-3-Clause
// The session: starts, refusals, timeouts and the procedures' steps.
#include <math.h>
#include <string.h>

#include "calibration.h"

namespace calibration {
namespace {
constexpr uint16_t kRcSettle_ms = 1000;
constexpr uint16_t kRcCentreBand_us = 100;   // around the centres taken: "back at the centre"
constexpr uint8_t kRcCentreSamples = 25;     // frames (~0.5 s at 22 ms) for the centres
constexpr float kCompassStep_gauss = 0.02f;  // a sample counts once the field moved this much

bool elapsed(uint32_t now_ms, uint32_t since_ms, uint32_t span_ms) { return (uint32_t)(now_ms - since_ms) >= span_ms; }
}  // namespace

void Session::emit(Message m, uint8_t value) {
  if (count_ == kQueue) {  // full: the oldest goes
    head_ = (uint8_t)((head_ + 1) % kQueue);
    --count_;
  }
  queue_[(head_ + count_) % kQueue] = Event{procedure_, m, value};
  ++count_;
}

bool Session::next_event(Event& e) {
  if (count_ == 0) return false;
  e = queue_[head_];
  head_ = (uint8_t)((head_ + 1) % kQueue);
  --count_;
  return true;
}

void Session::finish(Message m, Failure f) {
  emit(m, (uint8_t)f);
  procedure_ = Procedure::kNone;
}

uint8_t esc_stops(const Inputs& in, bool kill_released) {
  uint8_t s = 0;
  if (in.armed) s |= kEscStopArmed;
  if (!in.rc_link) {
    s |= kEscStopRadioLost;
  } else if (!in.throttle_low) {
    s |= kEscStopThrottleUp;
  }
  if (!in.kill_channel_ok) {
    s |= kEscStopKillChannelLost;
  } else if (in.kill && kill_released) {
    s |= kEscStopKillSwitch;
  }
  return s;
}

void Session::set_work(void* memory) {
  if (active()) return;  // a running procedure keeps its sums
  w_ = (Work*)memory;
}

bool Session::start(Procedure p, const Inputs& in) {
  if (p == Procedure::kNone) return false;
  const Procedure running = procedure_;
  procedure_ = p;  // so the refusal names what was asked for
  Message refusal = Message::kCount;
  if (running != Procedure::kNone) {
    refusal = Message::kRefusedBusy;
  } else if (in.armed) {
    refusal = Message::kRefusedArmed;
  } else if (!w_) {
    refusal = Message::kRefusedNoMemory;
  } else if (p == Procedure::kEsc && (esc_stops(in, false) & (kEscStopRadioLost | kEscStopKillChannelLost))) {
    refusal = Message::kRefusedNoRadio;
  } else if (p == Procedure::kEsc && (esc_stops(in, false) & kEscStopThrottleUp)) {
    refusal = Message::kRefusedThrottleUp;
  } else if (((p == Procedure::kLevel || p == Procedure::kSixPosition) && !(in.healthy & quad::kSensorAccel)) ||
             (p == Procedure::kCompass && !(in.healthy & quad::kSensorMag)) ||
             (p == Procedure::kTransmitter && !in.rc_link)) {
    refusal = Message::kRefusedNoSensor;  // the sensor (or the radio) the procedure reads is missing
  }
  if (refusal != Message::kCount) {
    emit(refusal);
    procedure_ = running;
    return false;
  }
  started_ms_ = step_ms_ = in.now_ms;
  moving_reported_ = false;
  memset((void*)w_, 0, sizeof *w_);  // plain sums and flags
  switch (p) {
    case Procedure::kCompass: w_->compass.fit.reset(); break;
    case Procedure::kTransmitter:
      for (ChannelRange& r : w_->rc.range) r = {0xFFFF, 0, 0};
      break;
    case Procedure::kEsc: w_->esc = Esc{EscStep::kConfirm, false}; break;
    default: break;
  }
  emit(Message::kStarted);
  if (p == Procedure::kEsc) emit(Message::kEscRemoveProps);
  if (p == Procedure::kLevel || p == Procedure::kSixPosition) emit(Message::kHoldStill);
  return true;
}

void Session::command(const Command& c, const Inputs& in, Calibration& cal) {
  switch (c.kind) {
    case CommandKind::kStart: start(c.procedure, in); break;
    case CommandKind::kAbort:
      if (!active()) {
        emit(Message::kNotRunning);
        break;
      }
      finish(Message::kAborted);
      break;
    case CommandKind::kConfirm:
      if (procedure_ != Procedure::kEsc) {
        emit(Message::kNotRunning);
        break;
      }
      update_esc(in, cal, true);
      break;
    case CommandKind::kDone:
      if (procedure_ == Procedure::kCompass) {
        if (!w_->compass.fit.solving()) update_compass(in, cal, true);  // else the fit already runs
      } else if (procedure_ == Procedure::kTransmitter) update_rc(in, cal, true);
      else emit(Message::kNotRunning);
      break;
    case CommandKind::kDeclination:
      cal.declination_rad = c.value;
      changed_ = true;
      emit(Message::kDeclinationSet);
      break;
    default: break;
  }
}

void Session::update(const Inputs& in, Calibration& cal) {
  if (!active()) return;
  if (in.armed) {  // cannot happen through the supervisor; a watchdog restore could
    finish(Message::kAborted);
    return;
  }
  // (Not a switch: avr-gcc turns that into a table in SRAM.)
  const uint32_t timeout = procedure_ == Procedure::kLevel         ? kLevelTimeout_ms
                           : procedure_ == Procedure::kSixPosition ? kSixPositionTimeout_ms
                           : procedure_ == Procedure::kCompass     ? kCompassTimeout_ms
                           : procedure_ == Procedure::kTransmitter ? kTransmitterTimeout_ms
                                                                   : 0;
  if (timeout && elapsed(in.now_ms, started_ms_, timeout)) {
    // The compass and the sticks finish with what they have when it is enough.
    if (procedure_ == Procedure::kCompass) {
      update_compass(in, cal, true);
    } else if (procedure_ == Procedure::kTransmitter) {
      update_rc(in, cal, true);
    } else {
      finish(Message::kTimedOut);
    }
    return;
  }
  switch (procedure_) {
    case Procedure::kLevel: update_level(in, cal); break;
    case Procedure::kSixPosition: update_six(in, cal); break;
    case Procedure::kCompass: update_compass(in, cal, false); break;
    case Procedure::kTransmitter: update_rc(in, cal, false); break;
    case Procedure::kEsc: update_esc(in, cal, false); break;
    case Procedure::kNone: break;
  }
}

namespace {
// The accelerometer with the stored offset and scale (no trim): what the level trim and the
// six-position faces are measured on.
quad::Vec3f scaled_accel(const quad::Vec3f& a, const Calibration& c, bool use_offsets) {
  if (!use_offsets) return a;
  return {(a.x - c.accel_offset_m_s2.x) * c.accel_scale.x, (a.y - c.accel_offset_m_s2.y) * c.accel_scale.y,
          (a.z - c.accel_offset_m_s2.z) * c.accel_scale.z};
}
}  // namespace

void Session::update_level(const Inputs& in, Calibration& cal) {
  if (!(in.fresh & quad::kSensorAccel)) return;
  const StillWindow::Result r = w_->six.still.add(scaled_accel(in.raw->accel_m_s2, cal, true));
  if (r == StillWindow::Result::kMoved) {
    if (!moving_reported_) emit(Message::kMoved);
    moving_reported_ = true;
    return;
  }
  if (r != StillWindow::Result::kStill) return;
  const quad::Vec3f m = w_->six.still.mean();
  const float n = sqrtf(m.x * m.x + m.y * m.y + m.z * m.z);
  const quad::Vec3f up = {m.x / n, m.y / n, m.z / n};
  figures_.trim_roll_rad = atan2f(-up.y, -up.z);
  figures_.trim_pitch_rad = atan2f(up.x, sqrtf(up.y * up.y + up.z * up.z));
  // Tilt from level: the angle between up and (0, 0, -1).
  if (!(-up.z >= cosf(kMaxLevelTrim_rad)) || fabsf(n - kGravity_m_s2) > 0.15f * kGravity_m_s2) {
    finish(Message::kFailed, Failure::kNotLevel);
    return;
  }
  cal.level_up = up;
  cal.done |= kDoneLevel;
  changed_ = true;
  finish(Message::kDone);
}

void Session::update_six(const Inputs& in, Calibration& cal) {
  if (!(in.fresh & quad::kSensorAccel)) return;
  const StillWindow::Result r = w_->six.still.add(in.raw->accel_m_s2);  // raw: this is what it fits
  if (r == StillWindow::Result::kMoved) {
    if (!moving_reported_) emit(Message::kMoved);
    moving_reported_ = true;
    return;
  }
  if (r != StillWindow::Result::kStill) return;
  const int8_t face = face_of(w_->six.still.mean());
  if (face < 0) return;  // between faces, still: wait
  if (w_->six.faces & (1u << face)) {
    if (moving_reported_) emit(Message::kFaceRepeated, (uint8_t)face);  // once per visit
    moving_reported_ = false;
    return;
  }
  moving_reported_ = false;
  w_->six.means[face] = w_->six.still.mean();
  w_->six.fit.add(w_->six.still.first_half_mean());
  w_->six.fit.add(w_->six.still.second_half_mean());
  w_->six.faces |= (uint8_t)(1u << face);
  uint8_t n = 0;
  for (uint8_t b = w_->six.faces; b; b &= (uint8_t)(b - 1)) ++n;
  emit(Message::kFaceCaptured, (uint8_t)(face * 16 + n));
  if (n < 6) return;
  const AccelFit f = w_->six.fit.solve(w_->six.means, 6);
  figures_.residual = f.residual_m_s2;
  if (!f.ok) {
    finish(Message::kFailed, Failure::kImplausible);
    return;
  }
  cal.accel_offset_m_s2 = f.offset_m_s2;
  cal.accel_scale = f.scale;
  // The old level trim was measured through the old offsets: it no longer holds.
  cal.level_up = {0, 0, -1};
  cal.done = (uint8_t)((cal.done | kDoneSixPosition) & ~kDoneLevel);
  changed_ = true;
  finish(Message::kDone);
}

void Session::update_compass(const Inputs& in, Calibration& cal, bool finish_now) {
  Compass& c = w_->compass;
  if (c.fit.solving()) {  // the fit runs a bounded step per iteration (finishing or not)
    step_compass(cal);
    return;
  }
  if (!finish_now) {
    if (!(in.fresh & quad::kSensorMag)) return;
    const quad::Vec3f m = in.raw->mag_gauss;
    const float dx = m.x - c.last.x, dy = m.y - c.last.y, dz = m.z - c.last.z;
    if (c.fit.count() > 0 && dx * dx + dy * dy + dz * dz < kCompassStep_gauss * kCompassStep_gauss) return;
    c.last = m;
    c.fit.add(m);
    const uint8_t cov = c.fit.coverage();
    if (cov != c.last_coverage && (cov % 4 == 0 || cov == 26)) emit(Message::kCoverage, cov);
    c.last_coverage = cov;
    if (cov < kAutoFinishBins || c.fit.count() < 2 * kMinCompassSamples) return;  // seen enough: fit
  }
  figures_.coverage = c.fit.coverage();
  if (figures_.coverage < kMinCoverageBins) {
    finish(Message::kFailed, Failure::kCoverage);
    return;
  }
  if (c.fit.count() < kMinCompassSamples) {
    finish(Message::kFailed, Failure::kTooFewSamples);
    return;
  }
  c.fit.begin_solve();  // the samples stop here; the fit takes the next iterations
}

void Session::step_compass(Calibration& cal) {
  EllipsoidFit::Result r;
  if (!w_->compass.fit.solve_step(r)) return;
  figures_.residual = r.residual;
  figures_.field_gauss = r.field_gauss;
  figures_.axis_ratio = r.axis_ratio;
  if (!r.ok) {
    finish(Message::kFailed, !r.covered                         ? Failure::kCoverage
                             : r.residual > kMaxCompassResidual ? Failure::kPoorFit
                                                                : Failure::kImplausible);
    return;
  }
  cal.hard_iron_gauss = r.hard_iron_gauss;
  memcpy(cal.soft_iron, r.soft_iron, sizeof cal.soft_iron);
  cal.done |= kDoneCompass;
  changed_ = true;
  finish(Message::kDone);
}

void Session::update_rc(const Inputs& in, Calibration& cal, bool finish_now) {
  Rc& r = w_->rc;
  if (finish_now) {
    if (!r.centres_taken) {
      finish(Message::kFailed, Failure::kTooFewSamples);
      return;
    }
    finish_rc(cal);
    return;
  }
  if (!in.rc_link || !in.rx) return;
  const quad::ReceiverPulses& rx = *in.rx;
  if (!r.centres_taken) {
    // Wait for the sticks centred and the throttle down (the gesture leaves them at the ends).
    if (!(rx.fresh & 0x0F)) return;
    bool centred = rx.pulse_us[0] < kStickLow_us;
    for (uint8_t i = 1; i < 4; ++i)
      centred = centred && rx.pulse_us[i] > kStickLow_us && rx.pulse_us[i] < kStickHigh_us;
    if (!centred) {
      r.centre_n = 0;
      memset(r.centre_sum, 0, sizeof r.centre_sum);
      return;
    }
    for (uint8_t i = 0; i < 4; ++i) r.centre_sum[i] += rx.pulse_us[i];
    if (++r.centre_n < kRcCentreSamples) return;
    for (uint8_t i = 0; i < 4; ++i) r.range[i].center_us = (uint16_t)(r.centre_sum[i] / r.centre_n);
    r.centres_taken = true;
    emit(Message::kCentresTaken);
    emit(Message::kMoveSticks);
    return;
  }
  for (uint8_t i = 0; i < quad::kReceiverChannels; ++i) {
    if (!(rx.fresh & (1u << i))) continue;
    const uint16_t p = rx.pulse_us[i];
    if (p < r.range[i].min_us) r.range[i].min_us = p;
    if (p > r.range[i].max_us) r.range[i].max_us = p;
  }
  // Done when every stick has a plausible range and all are back: centred, throttle down.
  bool done = true, back = rx.pulse_us[0] < r.range[0].min_us + kRcCentreBand_us;
  for (uint8_t i = 0; i < 4; ++i) {
    ChannelRange t = r.range[i];
    done = done && plausible_stick(t, i != 0);
    if (i != 0)
      back = back && rx.pulse_us[i] + kRcCentreBand_us > t.center_us && rx.pulse_us[i] < t.center_us + kRcCentreBand_us;
  }
  if (!(done && back)) {
    r.settled_ms = 0;
    return;
  }
  r.settled_ms = (uint16_t)(r.settled_ms + (uint16_t)(in.now_ms - step_ms_));
  step_ms_ = in.now_ms;
  if (r.settled_ms >= kRcSettle_ms) finish_rc(cal);
}

void Session::finish_rc(Calibration& cal) {
  Rc& r = w_->rc;
  for (uint8_t i = 0; i < 4; ++i) {
    if (!plausible_stick(r.range[i], i != 0)) {
      finish(Message::kFailed, Failure::kImplausible);
      return;
    }
  }
  for (uint8_t i = 0; i < 4; ++i) cal.rc[i] = r.range[i];
  // The switches: their ends when they were moved through a plausible range.
  for (uint8_t i = 4; i < quad::kReceiverChannels; ++i) {
    ChannelRange t = r.range[i];
    if (t.min_us >= kMinPulse_us && t.max_us <= kMaxPulse_us && t.max_us >= t.min_us + 400) {
      t.center_us = (uint16_t)((t.min_us + t.max_us) / 2);
      cal.rc[i] = t;
    }
  }
  cal.done |= kDoneTransmitter;
  changed_ = true;
  finish(Message::kDone);
}

bool Session::esc_guard(const Inputs& in) {
  if (procedure_ != Procedure::kEsc) return false;
  if (in.kill_channel_ok && !in.kill) w_->esc.kill_released = true;
  const uint8_t stops = esc_stops(in, w_->esc.kill_released);
  if (!stops) return true;
  // finish() ends the override: the mixer's disarmed minimum from this iteration on.
  emit(Message::kAborted, stops);
  procedure_ = Procedure::kNone;
  return false;
}

void Session::update_esc(const Inputs& in, Calibration& cal, bool confirm) {
  if (!esc_guard(in)) return;
  switch (w_->esc.step) {
    case EscStep::kConfirm:
      if (confirm && in.kill) {
        emit(Message::kEscKillSwitchOn);  // the sequence waits for channel 6 in run
      } else if (confirm) {
        w_->esc.step = EscStep::kMax;
        step_ms_ = in.now_ms;
        emit(Message::kEscMaxConnectBattery);
      } else if (elapsed(in.now_ms, step_ms_, kEscConfirmTimeout_ms)) {
        finish(Message::kTimedOut);
      }
      break;
    case EscStep::kMax:
      if (confirm) {
        w_->esc.step = EscStep::kMin;
        step_ms_ = in.now_ms;
        emit(Message::kEscMin);
      } else if (elapsed(in.now_ms, step_ms_, kEscMaxTimeout_ms)) {
        finish(Message::kTimedOut);  // the override ends: minimum pulses, nothing taught
      }
      break;
    case EscStep::kMin:
      if (elapsed(in.now_ms, step_ms_, kEscMin_ms)) {
        cal.done |= kDoneEsc;
        changed_ = true;
        finish(Message::kDone);
      }
      break;
  }
}

bool Session::esc_override(const Inputs& in, quad::MotorPulses& pulses, const Calibration& cal) {
  if (!esc_guard(in)) return false;
  const uint16_t p = w_->esc.step == EscStep::kMax ? cal.esc_max_us : cal.esc_min_us;
  for (uint16_t& q : pulses.pulse_us) q = p;
  return true;
}

}  // namespace calibration
