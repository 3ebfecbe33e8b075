// SPDX-License-Identifier: BSD-3-Clause
// flight.cpp - wiring only: every decision is in a library; this file passes values between them
// in the order the header gives, with the configuration from config.h.
#include "flight.h"

#include <math.h>
#include <string.h>

#include "altitude.h"
#include "attitude.h"
#include "battery.h"
#include "cal_console.h"
#include "calibration.h"
#include "chirp.h"
#include "config.h"
#include "console.h"
#include "control.h"
#include "gps.h"
#include "hal/adc.h"
#include "hal/clock.h"
#include "hal/esc_pwm.h"
#include "hal/gpio.h"
#include "hal/progmem.h"
#include "hal/pulse_capture.h"
#include "hal/system.h"
#include "hal/uart.h"
#include "imu.h"
#include "log_task.h"
#include "mixer.h"
#include "nav.h"
#include "programme.h"
#include "receiver.h"
#include "safety.h"
#include "stick_mapping.h"
#include "storage.h"

static_assert(sizeof(safety::ResetRecord) <= hal::system::kRetainedBytes,
              "the reset record must fit the RAM the start-up code leaves alone");

namespace flight {
namespace {

// One call site for each excitation's settings: on the AVR the constants a struct is built from
// are a block of SRAM (.rodata lives there), one per inlined copy.
__attribute__((noinline)) chirp::SweepConfig sweep_settings(chirp::Axis axis) { return config::sweep_config(axis); }
__attribute__((noinline)) chirp::DoubletConfig doublet_settings(chirp::Axis axis) {
  return config::doublet_config(axis);
}

// Every object of the flight pipeline, owned in one place: on the host a reset is one assignment.
struct Flight {
  // ---- sensing ----
  imu::Imu imu;
  attitude::Estimator estimator;
  attitude::GyroBiasCalibrator gyro_cal;
  quad::ImuSample sample = {};
  quad::Vec3f gyro_bias_rad_s = {0, 0, 0};
  uint32_t last_sample_us = 0;
  bool bias_known = false;  // calibrated, or restored from the reset record
  bool estimating = false;
  uint8_t ever_healthy = 0;  // quad::SensorBit seen healthy since start-up
  // What the law was given and what it commanded this iteration, for the log (telemetry()).
  quad::Setpoints flown_sp = {};
  quad::VirtualCommands flown_u = {};

  // ---- height (libs/altitude, docs/altitude.md) ----
  altitude::VerticalEstimator vertical{config::vertical_config()};
  altitude::AltitudeHold alt_hold{config::hold_config()};
  altitude::HoverLearner hover{config::hover_config()};
  altitude::LandDetector land{config::land_config()};

  // ---- pilot ----
  receiver::Receiver receiver{config::receiver_config()};
  receiver::KillSwitch kill{
      receiver::Switch(config::kSwitchLow_us, config::kSwitchHigh_us, config::kKillDebounceFrames)};
  receiver::Switch script_switch{config::kSwitchLow_us, config::kSwitchHigh_us, config::kScriptDebounceFrames};
  receiver::Switch alt_switch{config::kSwitchLow_us, config::kSwitchHigh_us, config::kAltHoldDebounceFrames};
  receiver::KillSwitchOutput ch6 = {false, false, false};
  stick_mapping::StickMapping sticks;
  quad::Setpoints pilot = {0, 0, 0, 0};
  bool arm_request = false;
  receiver::Switch::Event script_event = receiver::Switch::Event::kNone;

  // ---- battery ----
  battery::Monitor battery{config::battery_config()};

  // ---- control ----
  safety::Supervisor supervisor{config::safety_config()};
  control::ActiveLaw law;
  mixer::Mixer mixer;
  // One sweep and one doublet, reconfigured for each programme item's axis.
  chirp::Sweep sweep{sweep_settings(chirp::Axis::kRoll)};
  chirp::Doublet doublet{doublet_settings(chirp::Axis::kRoll)};
  programme::Programme programme{config::kProgrammeItems};
  programme::Item item = {programme::Kind::kNone, chirp::Axis::kRoll};  // the last one started
  uint8_t item_index = 0;
  quad::MotorPulses pulses = {{1000, 1000, 1000, 1000}};
  bool esc_ok = false;
  bool loop_healthy = true;

  // ---- field calibration (the EEPROM record, its use and the procedures) ----
  calibration::Calibration cal;  // init(): the defaults, then the EEPROM's record
  calibration::Corrector corrector;
  calibration::Session cal_session;
  calibration::GestureDetector gesture;
  calibration::CommandReader commands;
  storage::Writer cal_writer;
  uint32_t conditions = 0;  // the last iteration's safety conditions (throttle low for the session)

  // ---- position ----
  gps::NmeaParser gps;
  gps::LocalFrame frame;
  nav::GpsKalman kalman;
  attitude::GpsAcceleration gps_accel;  // the craft's own acceleration, out of the accelerometer
  nav::Navigator navigator;
  nav::NavOutput nav_out = {};
  bool mission_active = false;
  bool position_valid = false;
  uint32_t last_fix_tod_ms = 0xFFFFFFFFu;

  // ---- reset record ----
  safety::ResetRecord record = {};
  safety::ResetKind reset_kind = safety::ResetKind::kPowerOn;
  bool resume = false;
  safety::Reason resume_failsafe = safety::Reason::kNone;

  uint32_t now_ms = 0;
  uint16_t dt_ms = 0;  // since the previous iteration: whole ms, 2 or 3 at 400 Hz
  uint8_t led_phase = 0;
  safety::Limits limits = safety::make_limits(config::kThrottleLowCollective, config::kArmMaxTilt_rad,
                                              config::kTumbleTilt_rad, config::kBootSettle_ms);
};
Flight g;
// Configuration rather than state (config::load_mission() fills it at init), and outside g so the
// linker drops its 129 bytes when the programme holds no mission.
nav::Mission g_mission;

bool script_running() { return g.sweep.active() || g.doublet.active() || g.mission_active; }
// Whether the item is still doing its job (a mission that reached its last waypoint holds there
// until channel 5 goes off, but it is done).
bool item_running() { return g.sweep.active() || g.doublet.active() || (g.mission_active && !g.nav_out.mission_done); }

void stop_script() {
  g.sweep.abort();
  g.doublet.abort();
  if (g.mission_active) g.navigator.stop();
  g.mission_active = false;
  g.nav_out.steering = false;
  g.nav_out.mission_done = false;
}

void start_item(uint8_t index) {
  const programme::Item item = config::programme_item(index);
  g.item = item;
  g.item_index = index;
  switch (item.kind) {
    case programme::Kind::kChirp:
      g.sweep.configure(sweep_settings(item.axis));
      g.sweep.start();
      break;
    case programme::Kind::kDoublet:
      g.doublet.configure(doublet_settings(item.axis));
      g.doublet.start();
      break;
    case programme::Kind::kMission:
      if (config::kProgrammeHasMission) {
        g.mission_active = gps::mission_fix_refusals(g.gps, config::mission_fix(), g.now_ms) == 0 &&
                           g.navigator.start_mission(g_mission, g.frame);
      }
      break;
    case programme::Kind::kNone: break;
  }
}

// The throttle as the safety logic sees it: in altitude hold the landing detector's, not the stick's.
float safety_throttle() {
  return altitude::throttle_for_safety(g.pilot.collective, g.alt_hold.active(), g.land.landed(), g.hover.hover());
}

uint32_t observed_conditions() {
  const quad::AttitudeState& a = g.estimator.state();
  const safety::Observations o = {g.receiver.link_ok(),
                                  g.ch6.channel_ok,
                                  g.ch6.kill,
                                  g.arm_request,
                                  safety_throttle(),
                                  g.estimating,
                                  a.roll_rad,
                                  a.pitch_rad,
                                  g.imu.healthy(),
                                  g.bias_known,
                                  g.now_ms,
                                  g.loop_healthy,
                                  g.esc_ok,
                                  g.battery.ok_to_arm(),
                                  g.battery.critical(),
                                  calibration::accel_ready(g.cal, config::kArmNeedsAccelCalibration),
                                  calibration::esc_ready(g.cal, config::kArmNeedsEscCalibration),
                                  g.cal_session.active(),
                                  g.vertical.valid(),
                                  g.land.landed()};
  return safety::conditions(o, g.limits);
}

void start_estimator() {
  g.estimator.set_gyro_bias(g.gyro_bias_rad_s);
  g.estimator.reset(g.sample);
  g.estimating = true;
  g.last_sample_us = g.sample.t_us;
}

calibration::Inputs cal_inputs() {
  return calibration::Inputs{g.now_ms,
                             g.supervisor.armed(),
                             (g.conditions & safety::kThrottleLow) != 0,
                             g.receiver.link_ok(),
                             &g.receiver.pulses(),
                             &g.sample,
                             g.imu.fresh(),
                             g.imu.healthy(),
                             g.ch6.kill,
                             g.ch6.channel_ok};
}

// A procedure's working sums are the SD log ring's last block while it runs (Session::set_work,
// docs/calibration.md: the log goes on in the other three blocks); given back once it is over.
static_assert(calibration::Session::kWorkBytes <= logger::format::kBlockBytes, "the sums must fit a log block");
bool start_procedure(calibration::Procedure p, const calibration::Inputs& in) {
  if (!g.cal_session.has_work()) g.cal_session.set_work(log_task::lend_block());
  return g.cal_session.start(p, in);
}
void return_work_if_idle() {
  if (g.cal_session.active() || !g.cal_session.has_work()) return;
  g.cal_session.set_work(nullptr);
  log_task::give_back();
}

// The stored calibration into everything that uses it (at start-up and after a procedure).
void apply_calibration() {
  g.corrector.configure(g.cal);
  g.sticks.configure(calibration::stick_config(g.cal, config::stick_config()));
  g.receiver.configure(calibration::receiver_config(g.cal, config::receiver_config()));
  attitude::Estimator::Config est = config::estimator_config();
  est.heading.declination_rad = g.cal.declination_rad;  // the hard and soft iron: the corrector's
  g.estimator.configure(est);
  // Calibration runs disarmed only: the estimate starts again from the next corrected sample
  // instead of converging onto the new level at the filter's (GPS-aided: 4 s) time constant.
  if (!g.supervisor.armed()) g.estimating = false;
}

// The loop's heartbeat in retained RAM: what a restore after a watchdog reset needs.
void refresh_record(float collective) {
  safety::refresh(g.record, g.supervisor.state(), g.supervisor.failsafe_reason(), collective,
                  config::kThrottleLowCollective, g.gyro_bias_rad_s);
  memcpy(hal::system::retained_ram(), &g.record, sizeof g.record);
}

}  // namespace

void recall_reset() {
#if !defined(__AVR__)
  // Host tests start the firmware many times in one process: every object over. (On the board
  // this runs once, after the C++ start-up code has constructed them.)
  g = Flight();
  g_mission = nav::Mission();
#endif
  safety::ResetRecord saved;
  memcpy(&saved, hal::system::retained_ram(), sizeof saved);
  const safety::Recall r = safety::recall(saved, hal::system::reset_cause());
  g.reset_kind = r.kind;
  g.resume = r.resume;
  g.record.watchdog_recoveries = r.watchdog_recoveries;
  g.record.collective = r.collective;
  g.gyro_bias_rad_s = r.gyro_bias_rad_s;
  g.resume_failsafe = r.failsafe_reason;
}

safety::ResetKind reset_kind() { return g.reset_kind; }

void init() {
  g.esc_ok = hal::esc::frame_hz() == config::kEscFrameHz;
  hal::adc::init();
  imu::InitReport report = g.imu.init(config::imu_config(), hal::clock::now_us());
  for (uint8_t s = 0; s < imu::kSensorCount; ++s) {
    if (report.error[s] == imu::Error::kNone) continue;
    console::text_P(PSTR("imu: sensor "));
    console::u32(s);
    console::text_P(PSTR(" failed: "));
    console::text_P(imu::error_name(report.error[s]));
    console::newline();
    console::drain();
  }
  g.cal = calibration::defaults(config::stick_config(), config::kEscCalibrationMin_us, config::kEscCalibrationMax_us);
  const storage::Status stored = storage::load(calibration::kRecord, &g.cal);
  cal_console::loaded(stored, g.cal);
  apply_calibration();

  g.law.init();
  console::text_P(PSTR("control law "));
  console::text_P(control::ActiveLaw::name_P());
  console::text_P(g.law.self_test() ? PSTR(": self-test ok") : PSTR(": SELF-TEST FAILED"));
  console::newline();
  g.law.reset();

  g.navigator.configure(config::nav_config());
  if (config::kProgrammeHasMission) config::load_mission(g_mission);

  if (g.resume) {
    // Back from a watchdog reset in flight: the saved gyro bias, no calibration, no boot grace.
    g.bias_known = true;
    g.supervisor.restore_armed(g.record.collective, g.resume_failsafe);
    console::text_P(PSTR("recovered armed after watchdog ("));
    console::u32(g.record.watchdog_recoveries);
    console::text_P(PSTR(")"));
    console::newline();
  } else {
    g.gyro_cal.start();
  }
  console::drain();
  refresh_record(g.record.collective);
}

void begin_iteration(uint32_t now_ms) {
  g.dt_ms = (uint16_t)(now_ms - g.now_ms);
  g.now_ms = now_ms;
}
void set_loop_healthy(bool healthy) { g.loop_healthy = healthy; }

void sensors_task() {
  g.imu.fetch(hal::clock::now_us());
  g.imu.get(g.sample);
  g.cal_session.update(cal_inputs(), g.cal);  // a running calibration sees the raw sample
  g.corrector.apply(g.sample, g.imu.fresh());
  g.ever_healthy |= g.imu.healthy();
  const uint8_t need = quad::kSensorAccel | quad::kSensorGyro;
  if (!g.estimating) {
    const bool both_fresh = (g.imu.fresh() & need) == need;
    if (both_fresh && !g.bias_known &&
        g.gyro_cal.add(g.sample.gyro_rad_s, g.sample.accel_m_s2) == attitude::GyroBiasCalibrator::Status::kDone) {
      g.gyro_bias_rad_s = g.gyro_cal.bias_rad_s();
      g.bias_known = true;
    }
    // A restored bias (watchdog recovery) starts the estimator at the first good sample.
    if (both_fresh && g.bias_known) start_estimator();
  } else {
    const float dt_s = attitude::sample_dt_s(g.sample.t_us, g.last_sample_us);
    g.last_sample_us = g.sample.t_us;
    g.estimator.update(g.sample, g.imu.fresh(), dt_s);
    // The earth-frame vertical acceleration from the filter's kept sines and cosines (no trig here).
    const attitude::ComplementaryFilter& f = g.estimator.filter();
    const float a_up = (g.imu.healthy() & quad::kSensorAccel)
                           ? altitude::up_acceleration_m_s2(g.sample.accel_m_s2, f.sin_roll(), f.cos_roll(),
                                                            f.sin_pitch(), f.cos_pitch())
                           : NAN;
    g.vertical.predict(a_up, dt_s);
  }
  g.vertical.set_on_ground(!g.supervisor.armed());
  g.vertical.set_rotors_turning(g.supervisor.armed());
  quad::BaroSample baro;
  if (g.imu.get_baro(baro)) {
    g.estimator.update_baro(baro);
    if (g.estimator.baro_altitude().referenced()) g.vertical.correct(g.estimator.baro_altitude().altitude_m());
  }
}

void radio_task() {
  hal::pulse_capture::Snapshot snap;
  hal::pulse_capture::read(snap);
  g.receiver.update(snap, hal::clock::now_ticks());
  const quad::ReceiverPulses& rx = g.receiver.pulses();
  g.pilot = g.sticks.map(rx);
  const uint8_t alive = g.receiver.alive_mask();
  const uint8_t kill_bit = 1u << receiver::kKill, script_bit = 1u << receiver::kScript;
  g.ch6 = g.kill.update(rx.pulse_us[receiver::kKill], rx.fresh & kill_bit, alive & kill_bit, g.receiver.link_ok());
  if (g.ch6.arm_request) g.arm_request = true;
  const receiver::Switch::Event e =
      g.script_switch.update(rx.pulse_us[receiver::kScript], rx.fresh & script_bit, alive & script_bit);
  if (e != receiver::Switch::Event::kNone) g.script_event = e;
  const uint8_t hold_bit = 1u << receiver::kAltHold;
  g.alt_switch.update(rx.pulse_us[receiver::kAltHold], rx.fresh & hold_bit, alive & hold_bit);
}

void control_task() {
  const bool was_armed = g.supervisor.armed();
  g.conditions = observed_conditions();
  g.supervisor.update(g.conditions, safety_throttle(), g.dt_ms);
  g.arm_request = false;
  const bool armed = g.supervisor.armed();
  if (armed && !was_armed) g.law.reset();  // bumpless start from the current state

  // The programme (channel 5) runs only in normal armed flight (and a mission only with its
  // sensors).
  const bool mission_next = config::programme_item(g.programme.current()).kind == programme::Kind::kMission;
  const programme::Edge edge = g.script_event == receiver::Switch::Event::kOn    ? programme::Edge::kOn
                               : g.script_event == receiver::Switch::Event::kOff ? programme::Edge::kOff
                                                                                 : programme::Edge::kNone;
  const programme::Decision d = g.programme.update(
      edge, safety::script_allowed(g.supervisor.state(), mission_next, g.imu.healthy()), item_running());
  if (d.action == programme::Action::kStop) {
    stop_script();
  } else if (d.action == programme::Action::kStart) {
    start_item(d.item);
  }
  g.script_event = receiver::Switch::Event::kNone;

  // Height: the estimate into the state the law sees; altitude hold (channel 7) on the pilot's
  // setpoints; the failsafe's stages on the estimate while it is valid.
  quad::AttitudeState state = g.estimator.state();
  state.altitude_m = g.vertical.height_m();
  state.climb_rate_m_s = g.vertical.climb_rate_m_s();
  const bool height_valid = g.vertical.valid();
  g.alt_hold.update(g.alt_switch.on(), height_valid, g.supervisor.state() == safety::State::kArmed, state.altitude_m,
                    state.climb_rate_m_s, config::kLoopDt_s, g.pilot.collective);
  quad::Setpoints sp = g.supervisor.apply(g.alt_hold.apply(g.pilot, g.hover.hover()), height_valid, g.hover.hover());
  if (g.mission_active && g.nav_out.steering) nav::apply(g.nav_out, sp);
  if (g.sweep.active()) g.sweep.update(config::kLoopDt_s);
  if (g.doublet.active()) g.doublet.update(config::kLoopDt_s);
  g.sweep.add_to(sp);
  g.doublet.add_to(sp);

  g.law.set_armed(armed);
  quad::VirtualCommands u = g.law.update(state, sp, config::kLoopDt_s);
  g.land.update(sp.vertical_mode, state.climb_rate_m_s, u.collective, g.hover.hover(), g.dt_ms);
  const attitude::ComplementaryFilter& f = g.estimator.filter();
  g.hover.update(u.collective, altitude::airborne(armed, height_valid, g.land.landed()), state.altitude_m,
                 state.climb_rate_m_s, f.cos_roll() * f.cos_pitch(), config::kLoopDt_s);
  g.sweep.add_to(u);
  g.doublet.add_to(u);
  g.pulses = g.mixer.mix(u, armed);
  // The ESC range sequence (never armed), stopped first by this iteration's kill switch and link.
  g.cal_session.esc_override(cal_inputs(), g.pulses, g.cal);
  hal::esc::write_us(g.pulses.pulse_us);
  g.flown_sp = sp;
  g.flown_u = u;
  refresh_record(sp.collective);
}

// Console commands, stick gestures, the session's messages (one a loop: the TX ring is 128
// bytes) and saving a changed calibration a byte per loop.
void calibration_task() {
  const calibration::Inputs in = cal_inputs();
  for (uint8_t n = 0; n < config::kConsoleBytesPerLoop; ++n) {
    const int16_t c = hal::uart::read(config::kConsolePort);
    if (c < 0) break;
    const calibration::Command cmd = g.commands.feed((uint8_t)c);
    if (cmd.kind == calibration::CommandKind::kShow) {
      cal_console::show(g.cal);
    } else if (cmd.kind == calibration::CommandKind::kUnknown) {
      cal_console::unknown_command();
    } else if (cmd.kind == calibration::CommandKind::kStart) {
      start_procedure(cmd.procedure, in);
    } else if (cmd.kind != calibration::CommandKind::kNone) {
      g.cal_session.command(cmd, in, g.cal);
    }
  }
  const calibration::Procedure gesture =
      g.gesture.update(g.receiver.pulses().pulse_us, g.supervisor.armed(), g.ch6.kill, g.receiver.link_ok(), g.dt_ms);
  if (gesture != calibration::Procedure::kNone) start_procedure(gesture, in);
  calibration::Event e;
  if (g.cal_session.next_event(e)) cal_console::event(e, g.cal_session.figures(), g.cal);
  if (g.cal_session.take_changed()) {
    apply_calibration();
    g.cal_writer.begin(calibration::kRecord, &g.cal);
  }
  g.cal_writer.step();
  return_work_if_idle();
}

bool start_calibration(calibration::Procedure p) {
  const bool started = start_procedure(p, cal_inputs());
  return_work_if_idle();
  return started;
}

// 10 Hz: one conversion of the pack's pin per run, started in the previous one.
void battery_task() {
  uint16_t counts;
  if (hal::adc::read(counts)) g.battery.update(counts, 1.0f / config::kBatteryHz);
  hal::adc::start(config::kBatteryAdcChannel);
}

void gps_task() {
  for (uint8_t n = 0; n < config::kGpsBytesPerLoop; ++n) {
    int16_t c = hal::uart::read(config::kGpsPort);
    if (c < 0) break;
    g.gps.encode((uint8_t)c, g.now_ms);
  }
  // One Kalman update per epoch (GGA and RMC of the same second carry the same position).
  if (g.gps.updated(gps::kLocation) && g.gps.location_time_of_day_ms() != g.last_fix_tod_ms &&
      gps::is_measured_fix(g.gps)) {
    g.last_fix_tod_ms = g.gps.location_time_of_day_ms();
    if (!g.frame.has_origin()) g.frame.set_origin(g.gps.location());
    float north_m, east_m;
    g.frame.to_ne_m(g.gps.location(), north_m, east_m);
    g.kalman.update_position(north_m, east_m, config::kGpsFixAge_s);
  }
  // RMC's speed and course (the EM-406a sends RMC after GGA, GSA and GSV, so not in GGA's epoch
  // above) give the craft's own acceleration to the estimator, and the Kalman filter the
  // velocity of GGA's epoch: RMC arrives up to ~0.9 s after its second, so as the velocity of
  // then (taken as the velocity of now it made the mission's hold circle +-8 m).
  if (g.gps.updated(gps::kSpeed) && g.gps.updated(gps::kCourse) && gps::is_measured_fix(g.gps)) {
    float vn, ve;
    gps::ground_velocity_ne_m_s(g.gps, vn, ve);
    g.gps_accel.add_velocity(vn, ve, g.now_ms);
    if (g.gps.location_time_of_day_ms() == g.last_fix_tod_ms) g.kalman.update_fix_velocity(vn, ve);
  }
  g.gps.clear_updated();
}

void nav_task() {
  const float dt_s = 1.0f / config::kNavHz;
  // Until the first fix there is nothing to predict (and the rotation costs six sin/cos).
  if (g.kalman.initialized()) {
    quad::Vec3f a = {0, 0, 0};
    if (g.estimating) a = g.estimator.earth_acceleration_m_s2(g.sample.accel_m_s2);
    g.kalman.predict(dt_s, a.x, a.y);
  }
  g.estimator.set_earth_acceleration(g.gps_accel.north_m_s2(g.now_ms), g.gps_accel.east_m_s2(g.now_ms),
                                     g.gps_accel.valid(g.now_ms));
  g.position_valid = g.kalman.initialized() && gps::is_measured_fix(g.gps) &&
                     g.gps.age_ms(gps::kLocation, g.now_ms) < config::kGpsStale_ms;
  if (g.mission_active) {
    nav::NavInput in = {g.kalman.north_m(),  g.kalman.east_m(),           g.kalman.north_m_s(),
                        g.kalman.east_m_s(), g.estimator.state().yaw_rad, g.position_valid};
    g.nav_out = g.navigator.update(in, dt_s);
  } else {
    g.nav_out.steering = false;
  }
}

// 10 Hz. Disarmed: a slow blink (1 Hz), twice as fast until the gyro is calibrated; armed: on;
// failsafe: fast flicker (5 Hz).
void led_task() {
  const uint8_t phase = g.led_phase = (uint8_t)((g.led_phase + 1) % 10);
  bool on;
  if (g.supervisor.in_failsafe()) {
    on = phase & 1;
  } else if (g.supervisor.armed()) {
    on = true;
  } else if (!g.bias_known) {
    on = (phase % 5) < 2;
  } else {
    on = phase < 5;
  }
  hal::gpio::write(config::kLedPin, on);
}

Status status() {
  Status s;
  s.state = g.supervisor.state();
  s.last_refusal = g.supervisor.last_refusal();
  s.failsafes = g.supervisor.failsafes();
  s.failsafe_reason = g.supervisor.failsafe_reason();
  s.last_reason = g.supervisor.last_reason();
  s.source = safety::setpoint_source(g.supervisor.state(), script_running(), g.mission_active && g.nav_out.steering);
  s.imu_healthy = g.imu.healthy();
  s.sensors_lost = safety::sensors_lost(g.ever_healthy, g.imu.healthy());
  s.imu_recoveries = g.imu.recoveries();
  s.gyro_calibrated = g.bias_known;
  s.rc_link = g.receiver.link_ok();
  s.rc_throttle_failsafe = g.receiver.throttle_failsafe();
  s.kill_channel_ok = g.ch6.channel_ok;
  s.kill_switch = g.kill.position();
  s.script_active = script_running();
  s.battery_v = g.battery.pack_v();
  s.battery_level = g.battery.level();
  s.reset_cause = g.reset_kind;
  s.watchdog_recoveries = g.record.watchdog_recoveries;
  s.attitude = g.estimator.state();
  s.pulses = g.pulses;
  s.gps_fix = g.gps.has_fix();
  s.gps_satellites = g.gps.satellites();
  s.gps_failed_checksums = (uint16_t)g.gps.counters().failed_checksum;
  s.position_valid = g.position_valid;
  s.north_m = g.kalman.north_m();
  s.east_m = g.kalman.east_m();
  s.height_m = g.vertical.height_m();
  s.climb_rate_m_s = g.vertical.climb_rate_m_s();
  s.height_valid = g.vertical.valid();
  s.alt_hold = g.alt_hold.active();
  s.landed = g.land.landed();
  s.hover_collective = g.hover.hover();
  s.calibration_done = g.cal.done;
  s.calibrating = g.cal_session.active();
  s.calibration_saving = g.cal_writer.busy();
  return s;
}

Telemetry telemetry() {
  Telemetry t;
  t.setpoints = g.flown_sp;
  t.commands = g.flown_u;
  t.script = g.sweep.active() ? g.sweep.output() : g.doublet.active() ? g.doublet.output() : 0.0f;
  const bool running = script_running();
  t.script_kind = (uint8_t)(running ? g.item.kind : programme::Kind::kNone);
  t.script_axis = (uint8_t)(running && g.item.kind != programme::Kind::kMission ? g.item.axis : chirp::Axis::kRoll);
  t.script_item = g.item_index;
  t.accel_m_s2 = g.sample.accel_m_s2;
  t.receiver = g.receiver.pulses();
  t.gps_fix = gps::is_measured_fix(g.gps);
  t.gps_fix_time_of_day_ms = g.last_fix_tod_ms;
  t.lat_e7 = g.gps.location().lat_e7;
  t.lon_e7 = g.gps.location().lon_e7;
  t.altitude_mm = g.gps.altitude_mm();
  t.speed_cm_s = (uint16_t)(g.gps.speed_knots_e3() * 463UL / 9000UL);  // 1 kn = 1852/3600 m/s
  t.course_cdeg = g.gps.course_cdeg();
  t.hdop_e2 = g.gps.hdop_e2();
  t.satellites = g.gps.satellites();
  t.fix_quality = g.gps.fix_quality();
  return t;
}

}  // namespace flight
