// SPDX-License-Identifier: BSD-3-Clause
// config.h - every pin, port, rate, gain choice, calibration and buffer size of the firmware, in
// one place. Library defaults apply where nothing is said here; the control law's gains are in
// its own folder (libs/control/laws/<law>/), chosen by the one line in libs/control/CMakeLists.txt.
#pragma once

#include <stdint.h>

#include "airframe.h"
#include "altitude.h"
#include "attitude.h"
#include "battery.h"
#include "calibration.h"
#include "chirp.h"
#include "gps.h"
#include "hal/adc.h"
#include "hal/board.h"
#include "hal/clock.h"
#include "hal/gpio.h"
#include "hal/progmem.h"
#include "hal/system.h"
#include "hal/uart.h"
#include "imu.h"
#include "logger.h"
#include "mixer.h"
#include "nav.h"
#include "programme.h"
#include "receiver.h"
#include "safety.h"
#include "stick_mapping.h"
#include "storage.h"

namespace config {

// ---- timing --------------------------------------------------------------------------------
// The loop rate: the one value every rate-dependent setting below derives from (the PID and
// chirp dt, the IMU's output data rates, the compass decimation, the log decimation, the loop
// health window). Set by the build (CMake cache QUAD_LOOP_HZ; the AVR build also makes
// quadfc-200hz.elf and quadfc-400hz.elf); 100 Hz is the paper's (it saw instability below 20 Hz).
#ifndef QUAD_LOOP_HZ
#define QUAD_LOOP_HZ 100
#endif
constexpr uint16_t kLoopHz = QUAD_LOOP_HZ;
constexpr float kLoopDt_s = 1.0f / kLoopHz;
constexpr uint32_t kLoopPeriod_us = 1000000UL / kLoopHz;
// A slow task (navigator, reports, battery, LED) runs on a tick only if its worst measured run
// ends within this much of the tick (libs/scheduler); else on the next tick. The rest of the
// period is the margin for interrupts and the loop's own bookkeeping. 70 %, not 85 %: a slow task
// then keeps off the ticks whose 100 Hz work is already long (SD hover bench: worst iteration
// 136,020 -> 124,120 cycles, p99 125,385 -> 118,689, mean unchanged); 60 % defers the 1 Hz
// reports so often that one is forced onto a long tick (worst 137,719).
constexpr uint16_t kSlowTaskDeadline_us = (uint16_t)(kLoopPeriod_us * 70UL / 100UL);
constexpr uint32_t kCpuHz = hal::board::kCpuHz;  // cmake/QuadBoard.cmake
constexpr uint32_t kLoopPeriodCycles = kCpuHz / kLoopHz;
constexpr uint32_t kTimerTickHz = hal::clock::kTickHz;
static_assert(kTimerTickHz / kLoopHz <= 0xFFFF, "loop period must fit Timer5's 16-bit compare (>= 31 Hz)");
static_assert(kTimerTickHz % kLoopHz == 0, "loop period must be a whole number of 0.5 us ticks");
static_assert(1000000UL % kLoopHz == 0, "the millisecond clock advances by whole microseconds per loop");
constexpr uint16_t kLoopPeriodTicks = (uint16_t)(kTimerTickHz / kLoopHz);
// The IMU's queued reads (accelerometer, gyro, compass: ~30 bytes, 0.75 ms at 400 kHz) go on the
// bus this long before each tick, run by the TWI interrupt, so the sensors task finds them done.
constexpr uint16_t kSensorPrefetch_us = 1000;
static_assert(kSensorPrefetch_us < kLoopPeriod_us / 2,
              "the prefetch must start after the iteration's own sensor reads");
constexpr uint16_t kNavHz = 10;    // the navigator costs ~27k cycles: 10 Hz, not 100
constexpr uint16_t kReportHz = 1;  // one console status line a second
// The watchdog must outlast the slowest legitimate iteration but catch a hung loop quickly. It
// runs in interrupt-and-reset mode (hal/system.h): the interrupt marks the reset as a watchdog
// reset after 120 ms, the reset follows after 240 ms, and the craft comes back armed from the
// reset record (safety.h), so a hang costs about a quarter of a second of control.
constexpr hal::system::WatchdogTimeout kWatchdog = hal::system::WatchdogTimeout::k120ms;
constexpr uint16_t kWatchdogTimeout_ms = 120;
static_assert(kWatchdogTimeout_ms * 1000UL >= 10 * kLoopPeriod_us,
              "the watchdog must ride out ten loop periods (a slow iteration is not a hang)");
// Arming waits this long after reset: sensors settle and the ESCs see minimum pulses long enough
// to arm themselves (SimonK wants ~2 s of low throttle).
constexpr uint16_t kBootSettle_ms = 4000;

// ---- console (USART0, the USB port) ----------------------------------------------------------
constexpr hal::uart::Port kConsolePort = hal::uart::Port::kUsart0;
constexpr uint32_t kConsoleBaud = 115200;
constexpr uint8_t kConsoleRxBytes = 32;
constexpr uint8_t kConsoleTxBytes = 128;

// ---- telemetry (USART1, the XBee; MAVLink: libs/telemetry, docs/telemetry.md) ------------------
constexpr hal::uart::Port kTelemetryPort = hal::uart::Port::kUsart1;
// The XBee Pro 900 ships at 9600; 57600 is the ground stations' usual rate. The streams are
// planned from this value (telemetry::StreamScheduler), so a slower radio only slows them.
constexpr uint32_t kTelemetryBaud = 57600;
constexpr uint8_t kTelemetryRxBytes = 64;  // 57.6 bytes arrive per loop at 57600
// One frame goes out per iteration at most, and 57600 baud drains 57.6 bytes per iteration, so
// a ring holding the longest streamed frame (SYS_STATUS, 55) suffices; RAM is the scarce part.
constexpr uint8_t kTelemetryTxBytes = 64;
constexpr uint8_t kTelemetryBytesPerLoop = 64;  // bound on parser work per iteration
constexpr uint8_t kTelemetrySystemId = 1;
constexpr uint16_t kTelemetryNoticeHz = 10;  // arming refusals and failsafes looked at (STATUSTEXT)
static_assert(kLoopHz % kTelemetryNoticeHz == 0, "the notice rate divides the loop rate");

// ---- GPS (USART2, GlobalSat EM-406a, NMEA 0183) ----------------------------------------------
constexpr hal::uart::Port kGpsPort = hal::uart::Port::kUsart2;
constexpr uint32_t kGpsBaud = 4800;       // 480 bytes/s (the paper's "4800 bytes/s" is baud)
constexpr uint8_t kGpsRxBytes = 64;       // 4.8 bytes arrive per loop; 64 ride out a 130 ms stall
constexpr uint8_t kGpsTxBytes = 2;        // nothing is sent to the receiver
constexpr uint8_t kGpsBytesPerLoop = 32;  // bound on parser work per iteration
constexpr uint16_t kGpsStale_ms = 2000;   // a fix older than this is no position
// A GGA position's age when its last byte is in: GGA leads the burst and its ~75 bytes take
// 0.16 s at 4800 baud (quad-sitl sends the burst from the instant of its fix; a real receiver
// adds its own output delay after the epoch: measure it against the 1PPS and add it here).
// nav::GpsKalman measures the fix against its state of then.
constexpr float kGpsFixAge_s = 0.16f;
// Starting a mission needs a 3D fix, HDOP <= 2.0 and 6 satellites, all younger than kGpsStale_ms
// (gps::mission_fix_refusals). HDOP 2.0 is the figure ArduPilot's GPS pre-arm check was long
// documented with; its GPS_HDOP_GOOD default has been 1.4 since 2015 (ardupilot_wiki PR #6059),
// which a 12-channel GPS-only receiver such as the EM-406a often misses (the gpslim236 capture
// flies at 1.7). 6 satellites: two more than a 3D fix needs, so losing one does not lose the fix
// mid-mission (Betaflight's GPS rescue asks for 8 by default: gps_rescue_min_sats).
// (A function, not a constexpr object: the object would take 7 bytes of SRAM.)
inline gps::FixRequirement mission_fix() { return {6, 200, kGpsStale_ms}; }

// ---- ESC outputs: pins 3, 5, 6, 7 (HAL channels 0..3 = motors 1..4) ---------------------------
constexpr uint16_t kEscFrameHz = 400;  // SimonK Afro ESCs take up to ~400 Hz updates

// ---- status LED (Arduino pin 13) -------------------------------------------------------------
constexpr hal::gpio::Pin kLedPin = {hal::gpio::Port::B, 7};

// ---- receiver (Spektrum AR6255 on A8..A13) ----------------------------------------------------
// Sticks: libs/stick_mapping's calibration (the paper's 1024..2048 us, centre 1536 us, +-45 deg,
// +-135 deg/s): the defaults until a transmitter calibration ("cal rc" or its stick gesture,
// docs/calibration.md) stores the measured ends and centres in the EEPROM.
// (constexpr, so the static_asserts below see the calibration; not a constexpr object, which
// avr-gcc would keep a copy of in SRAM.)
constexpr stick_mapping::Config stick_config() { return stick_mapping::Config(); }
constexpr uint16_t kRxMinValid_us = 900;  // pulses outside 900..2100 us are no pulses
constexpr uint16_t kRxMaxValid_us = 2100;
constexpr uint16_t kRxHold_ms = 300;         // a channel holds its last good value this long
constexpr uint16_t kRxLinkTimeout_ms = 200;  // no good stick pulse for this long: link lost
constexpr uint16_t kRxFramePeriod_ms = 22;   // the AR6255's frame
// A throttle pulse below this is the receiver's own failsafe (ArduPilot FS_THR_VALUE 975 us);
// this many in a row are link loss at once.
constexpr uint16_t kThrottleFailsafe_us = 975;
constexpr uint8_t kThrottleFailsafeFrames = 3;
// The receiver's failsafe values use the same centre and minimum, so a held stick reads as
// centred and a held throttle as closed, not as a small command.
inline receiver::Config receiver_config() {
  receiver::Config c;
  c.min_valid_us = kRxMinValid_us;
  c.max_valid_us = kRxMaxValid_us;
  c.hold_ms = kRxHold_ms;
  c.link_timeout_ms = kRxLinkTimeout_ms;
  c.throttle_failsafe_us = kThrottleFailsafe_us;
  c.throttle_failsafe_frames = kThrottleFailsafeFrames;
  const stick_mapping::Config sticks = stick_config();
  c.failsafe_us[receiver::kThrottle] = sticks.throttle.min_us;
  c.failsafe_us[receiver::kRoll] = sticks.roll.center_us;
  c.failsafe_us[receiver::kPitch] = sticks.pitch.center_us;
  c.failsafe_us[receiver::kYaw] = sticks.yaw.center_us;
  return c;
}
// Channel 6 (kill) and channel 5 (script) are two-position switches: "off" below, "on" above.
constexpr uint16_t kSwitchLow_us = 1400;
constexpr uint16_t kSwitchHigh_us = 1600;
// Switch changes count after this many consecutive agreeing frames. ArduPilot debounces switches
// for 200 ms; the kill switch takes two frames (44 ms at 22 ms a frame) instead: one corrupted
// frame can no longer stop the motors in flight, and a real kill still acts within 50 ms, where
// 200 ms would give a pilot reaching for the switch in an emergency nine more frames of power.
constexpr uint8_t kKillDebounceFrames = 2;
constexpr uint8_t kScriptDebounceFrames = 9;  // ~200 ms: starting a chirp is not urgent
// Arming wants the throttle stick at the bottom (collective below this): the mixer's ground idle.
constexpr float kThrottleLowCollective = mixer::kGroundIdleCollective;
// Arming wants the craft roughly level (Betaflight's small_angle).
constexpr float kArmMaxTilt_rad = 25.0f * 3.14159265f / 180.0f;
// Tilt beyond this for safety::Config::tumble_ms is a tumble (Crazyflie: 60 deg, 1 s).
constexpr float kTumbleTilt_rad = 60.0f * 3.14159265f / 180.0f;

// What the safety logic relies on, checked where the numbers are.
static_assert(kRxHold_ms > kRxLinkTimeout_ms,
              "link loss must be declared while the throttle still holds the pilot's last real value: "
              "that is what makes 'throttle low at link loss' mean 'on the ground'");
static_assert(kRxMinValid_us < kThrottleFailsafe_us && kThrottleFailsafe_us < stick_config().throttle.min_us,
              "the receiver's failsafe throttle must be a valid pulse below the stick range, or a real "
              "closed throttle would read as link loss (or the failsafe value as a pulse glitch)");
static_assert(kThrottleFailsafeFrames * kRxFramePeriod_ms < kRxLinkTimeout_ms,
              "the throttle-value failsafe must act before the plain link timeout would");
static_assert(kKillDebounceFrames >= 2, "one corrupted frame must not stop the motors in flight");
static_assert(kKillDebounceFrames * kRxFramePeriod_ms <= 50, "a kill must act within about 50 ms");
static_assert(kKillDebounceFrames * kRxFramePeriod_ms < kRxLinkTimeout_ms,
              "channel 6 must be able to kill before its own loss is declared");
static_assert(kRxMinValid_us < kSwitchLow_us && kSwitchLow_us < kSwitchHigh_us && kSwitchHigh_us < kRxMaxValid_us,
              "switch thresholds must lie inside the valid pulse range with a dead band between them");
static_assert(kTumbleTilt_rad > kArmMaxTilt_rad, "a craft level enough to arm must not count as tumbling");
static_assert(kTumbleTilt_rad > 45.0f * 3.14159265f / 180.0f, "full stick (45 deg) must not look like a tumble");

// ---- IMU (GY-80 on I2C) -----------------------------------------------------------------------
// Orientation: arrow forward, parts up. The output data rates follow the loop, so every
// iteration gets a new sample (the gyro's stale check counts fetches without one).
constexpr uint8_t kMagMaxHz = 50;  // the compass's fetch rate (HMC5883L continuous mode: 75 Hz)
static_assert(kLoopHz <= 400, "the IMU rates below go up to a 400 Hz loop");
inline imu::Config imu_config() {
  imu::Config c;
  c.accel.rate = kLoopHz <= 100   ? imu::Adxl345::Rate::k100Hz
                 : kLoopHz <= 200 ? imu::Adxl345::Rate::k200Hz
                                  : imu::Adxl345::Rate::k400Hz;
  c.gyro.rate = kLoopHz <= 200 ? imu::L3g4200d::RateBandwidth::k200Hz_25Hz : imu::L3g4200d::RateBandwidth::k400Hz_25Hz;
  c.mag_every = (uint8_t)(kLoopHz / kMagMaxHz > 0 ? kLoopHz / kMagMaxHz : 1);
  return c;
}

// ---- attitude estimator (libs/attitude) --------------------------------------------------------
// The accelerometer's tilt correction and the compass's heading correction at 25 Hz each, on
// different steps, at any loop rate: their time constants (1 s, 5 s) make more pointless, and
// each costs more than the gyro integration it corrects (docs/loop-budget.md).
constexpr float kTiltCorrectionInterval_s = 0.04f;
constexpr float kHeadingCorrectionInterval_s = 0.04f;
inline attitude::Estimator::Config estimator_config() {
  attitude::Estimator::Config c;
  c.tilt_interval_s = kTiltCorrectionInterval_s;
  c.heading_interval_s = kHeadingCorrectionInterval_s;
  return c;
}

// ---- height: vertical estimator, altitude hold, controlled descent (docs/altitude.md) --------
// Altitude hold is channel 7 (PK6 = A14, PCINT22): a two-position switch, "on" above
// kSwitchHigh_us. Channels 5 and 6 are the script and the kill switch; a six-channel receiver
// (the paper's AR6255) leaves channel 7 silent, which is "off". Throttle stick at centre holds the
// height, deflection past the dead band commands a climb rate up to the limits below.
constexpr uint8_t kAltHoldDebounceFrames = 5;  // ~110 ms: a mode change is not urgent
constexpr float kPilotSpeedUp_m_s = 2.5f;      // ArduCopter PILOT_SPEED_UP default 250 cm/s
constexpr float kPilotSpeedDown_m_s = 2.5f;    // PILOT_SPEED_DN default 0 = PILOT_SPEED_UP
constexpr float kPilotAccelZ_m_s2 = 2.5f;      // PILOT_ACCEL_Z default 250 cm/s/s
constexpr float kThrottleDeadband = 0.1f;      // THR_DZ default 100 (of 1000) each side of centre
// The failsafe descends at this rate on the estimate (ArduCopter LAND_SPEED default 50 cm/s).
constexpr float kLandSpeed_m_s = 0.5f;
constexpr uint16_t kControlledDescend_ms = 60000;  // 30 m at 0.5 m/s; then disarm as before
constexpr float kDescentMargin = 0.03f;            // the descent's feed-forward: learnt hover - this
inline altitude::EstimatorConfig vertical_config() { return altitude::EstimatorConfig(); }
inline altitude::HoldConfig hold_config() {
  altitude::HoldConfig c;
  c.deadband = kThrottleDeadband;
  c.climb_max_m_s = kPilotSpeedUp_m_s;
  c.descend_max_m_s = kPilotSpeedDown_m_s;
  c.accel_max_m_s2 = kPilotAccelZ_m_s2;
  return c;
}
// The hover collective starts from the airframe's figure and is learnt in flight.
inline altitude::HoverConfig hover_config() {
  altitude::HoverConfig c;
  c.initial = airframe::kHoverCommand;
  return c;
}
inline altitude::LandConfig land_config() { return altitude::LandConfig(); }
static_assert(kLandSpeed_m_s > 0.1f && kLandSpeed_m_s <= kPilotSpeedDown_m_s, "a descent rate the pilot could fly");

// ---- safety ------------------------------------------------------------------------------------
constexpr uint16_t kFailsafeHold_ms = 1000;
constexpr uint16_t kFailsafeDescend_ms = 20000;
constexpr uint16_t kTumble_ms = 1000;  // Crazyflie's supervisor
constexpr uint16_t kLanded_ms = 5000;  // Betaflight auto_disarm_delay (ArduCopter DISARM_DELAY: 10 s)
constexpr uint16_t kRestoreGrace_ms = 250;
// Stage 2 of the failsafe without a valid height estimate (the fallback): a touch below hover,
// level, so the craft settles into a slow descent; trim this for your craft's weight. With a
// valid estimate stage 2 descends at kLandSpeed_m_s instead (below).
constexpr float kDescentCollective = airframe::kHoverCommand - 0.03f;
inline safety::Config safety_config() {
  safety::Config c;
  c.hold_ms = kFailsafeHold_ms;
  c.descend_ms = kFailsafeDescend_ms;
  c.descent_collective = kDescentCollective;
  c.tumble_ms = kTumble_ms;
  c.landed_ms = kLanded_ms;
  c.restore_grace_ms = kRestoreGrace_ms;
  c.descent_rate_m_s = kLandSpeed_m_s;
  c.controlled_descend_ms = kControlledDescend_ms;
  c.descent_margin = kDescentMargin;
  return c;
}
static_assert(kDescentCollective < airframe::kHoverCommand && kDescentCollective > kThrottleLowCollective,
              "the failsafe descent must sink, but with the motors turning");
static_assert(kRestoreGrace_ms * 1000UL >= 2000UL * kRxFramePeriod_ms + 2 * kLoopPeriod_us,
              "after a watchdog reset the receiver needs a frame or two to be heard again");
static_assert(kRestoreGrace_ms <= kRxLinkTimeout_ms + 100,
              "a restored craft without a link must fall into the link failsafe about as soon as usual");
static_assert(kLanded_ms > kFailsafeHold_ms, "a short throttle chop in the air is not a landing");

// ---- battery (the pack through a divider on A0 = ADC0 = PF0) -----------------------------------
// 10 k over 3.3 k: pack / pin = 13.3 / 3.3 = 4.03, so a full 4S pack (16.8 V) is 4.17 V at the
// pin, under the 5 V AVcc reference. Calibrate: measure the pack with a meter and the status
// line's bat= together, then set kBatteryDividerRatio *= meter / bat.
constexpr uint8_t kBatteryAdcChannel = 0;
constexpr float kBatteryDividerRatio = 4.03f;
constexpr float kAdcReference_V = 5.0f;
constexpr uint8_t kBatteryCells = 4;  // the paper's 4S1P 5000 mAh pack
constexpr float kBatteryWarnCell_V = 3.5f;
constexpr float kBatteryCriticalCell_V = 3.3f;
constexpr uint16_t kBatteryCritical_ms = 10000;  // ArduPilot BATT_LOW_TIMER
constexpr uint16_t kBatteryHz = 10;
inline battery::Config battery_config() {
  battery::Config c;
  c.divider_ratio = kBatteryDividerRatio;
  c.reference_v = kAdcReference_V;
  c.full_scale_counts = hal::adc::kFullScaleCounts;
  c.cells = kBatteryCells;
  c.warn_cell_v = kBatteryWarnCell_V;
  c.critical_cell_v = kBatteryCriticalCell_V;
  c.critical_ms = kBatteryCritical_ms;
  return c;
}
static_assert(4.2f * kBatteryCells / kBatteryDividerRatio < kAdcReference_V,
              "a full pack must stay below the ADC reference, or the monitor reads a clipped voltage");
static_assert(kBatteryCriticalCell_V < kBatteryWarnCell_V, "the warning must come before the critical level");
static_assert(kLoopHz % kBatteryHz == 0, "the battery task rate must divide the loop rate");

// ---- the flight-test programme on channel 5 (libs/programme) -------------------------------
// Each off-to-on flip of channel 5 runs the next item; flipping off aborts it (the next flip runs
// it again); after the last item the list starts over (programme.h has the rules). The paper's
// flight test: a chirp per axis, then doublets to validate the identified models.
constexpr programme::Item kProgramme[] PROGMEM = {
    {programme::Kind::kChirp, chirp::Axis::kRoll},    {programme::Kind::kChirp, chirp::Axis::kPitch},
    {programme::Kind::kChirp, chirp::Axis::kYaw},     {programme::Kind::kDoublet, chirp::Axis::kRoll},
    {programme::Kind::kDoublet, chirp::Axis::kPitch}, {programme::Kind::kMission, chirp::Axis::kRoll},
};
constexpr uint8_t kProgrammeItems = sizeof kProgramme / sizeof kProgramme[0];
static_assert(kProgrammeItems > 0 && kProgrammeItems < 255, "the programme needs an item, and an index fits a byte");
constexpr bool programme_has_mission(uint8_t i = 0) {
  return i < kProgrammeItems && (kProgramme[i].kind == programme::Kind::kMission || programme_has_mission(i + 1));
}
// Without a mission item the waypoint list (129 bytes of RAM) is not linked.
constexpr bool kProgrammeHasMission = programme_has_mission();
inline programme::Item programme_item(uint8_t index) {
  programme::Item item;
  memcpy_P(&item, &kProgramme[index < kProgrammeItems ? index : 0], sizeof item);
  return item;
}
// Excitation 10 % of the control limit, as the paper: of the stick's angle limit for roll and
// pitch (+-45 deg: 0.079 rad), of its rate limit for yaw (+-135 deg/s: 0.24 rad/s).
constexpr float kExcitationFraction = 0.10f;
inline float excitation(chirp::Axis axis) {
  return kExcitationFraction *
         (axis == chirp::Axis::kYaw ? stick_config().max_yaw_rate_rad_s : stick_config().max_tilt_rad);
}
inline chirp::SweepConfig sweep_config(chirp::Axis axis) {
  chirp::SweepConfig c;  // C1 = 4.0, C2 = 0.0187, 3 s trim holds
  c.axis = axis;
  c.injection = chirp::Injection::kSetpoint;  // through the closed loop, as the paper flew it
  // 0.5-25 rad/s over 75 s: on the paper's identified models this recovers every coefficient
  // within 4.4% over 30 noise seeds (0.5-15 rad/s over 60 s: 5.1%; tests/tools/sysid). The same
  // band for yaw: its rate poles sit near 12.8 rad/s, inside it.
  c.w_min_rad_s = 0.5f;
  c.w_max_rad_s = 25.0f;
  c.sweep_s = 75.0f;
  c.amplitude = excitation(axis);
  return c;
}
inline chirp::DoubletConfig doublet_config(chirp::Axis axis) {
  chirp::DoubletConfig c;
  c.axis = axis;
  c.amplitude = 1.25f * excitation(axis);
  c.half_period_s = 1.0f;
  c.trim_hold_s = 1.0f;
  return c;
}

// ---- waypoint mission (programme::Kind::kMission) --------------------------------------------
inline nav::NavConfig nav_config() { return nav::NavConfig(); }  // declination: set for the site
// The default mission: a 20 m square around the origin, flown at the pilot's height (the
// navigator steers roll, pitch and yaw; the throttle stays the pilot's). Set the origin to your
// field (quad-sitl's scenarios use the same one by default); the offsets are north/east metres.
constexpr int32_t kMissionOriginLat_e7 = 473977420;  // 47.397742 N
constexpr int32_t kMissionOriginLon_e7 = 85455940;   // 8.545594 E
constexpr float kMissionAlt_m = 2.0f;
constexpr float kMissionAcceptance_m = 3.0f;  // a few times the EM-406a's wander (1-2 m)
inline void load_mission(nav::Mission& mission) {
  static const float kOffsets_m[][2] PROGMEM = {{20, 0}, {20, 20}, {0, 20}, {0, 0}};
  gps::LocalFrame frame;
  frame.set_origin(gps::Location{kMissionOriginLat_e7, kMissionOriginLon_e7});
  constexpr uint8_t kCount = sizeof kOffsets_m / sizeof kOffsets_m[0];
  for (uint8_t i = 0; i < kCount; ++i) {
    const gps::Location p = frame.from_ne_m(pgm_read_float(&kOffsets_m[i][0]), pgm_read_float(&kOffsets_m[i][1]));
    mission.add(nav::Waypoint{p, kMissionAlt_m, kMissionAcceptance_m});
  }
}

// ---- field calibration (libs/calibration, docs/calibration.md) --------------------------------
// Arming is refused ("accel-not-calibrated", "esc-not-calibrated") until these are done: a level
// board is what the arming tilt check and the level the craft holds rely on, and ESCs that were
// never taught the range start at different pulses (the craft yaws or tips on take-off).
constexpr bool kArmNeedsAccelCalibration = true;
constexpr bool kArmNeedsEscCalibration = true;
// The range the ESC sequence teaches: the mixer's (airframe.h).
constexpr uint16_t kEscCalibrationMin_us = (uint16_t)airframe::kPulseMin_us;
constexpr uint16_t kEscCalibrationMax_us = (uint16_t)airframe::kPulseMax_us;
constexpr uint8_t kConsoleBytesPerLoop = 8;  // console commands: 115200 baud is ~115 bytes a loop
static_assert(storage::fits(calibration::kRecord, hal::board::kEepromBytes), "the EEPROM map must fit the chip");

// ---- SD card flight log (libs/logger, firmware/log_task.cpp) --------------------------------
// One file per power-up, created at start-up (docs/logging.md says why). The ring: 4 x 512
// bytes hold 28 rows, 280 ms at 100 Hz, so a 200 ms card stall loses nothing.
constexpr uint8_t kLogRingBlocks = 4;
inline logger::LogConfig log_config() {
  logger::LogConfig c;
  c.sd.init_clock_hz = 250000;  // identification at <= 400 kHz
  c.sd.run_clock_hz = 8000000;  // F_CPU / 2
  c.sd.crc = false;             // each block carries its own CRC16; the card's check is optional
  c.sd.write_timeout_ms = 600;  // beyond the spec's 250/500 ms the card counts as failed
  c.file_blocks = 65536;        // 32 MiB, 75 min at 100 Hz
  c.min_file_blocks = 2048;     // 1 MiB (13 min)
  c.pre_erase = false;          // erasing 32 MiB takes seconds on some cards; the reader needs none
  c.bytes_per_step = 160;       // SPI bytes per iteration: a block every 4 iterations
  c.open_budget_ms = 5000;      // a card slower than this to make the file boots with the log off
  return c;
}
constexpr uint16_t kLogStatusHz = 1;
// Rows are written at this rate whatever the loop's (the sysid tools and the card's bandwidth are
// sized for it); the log task runs at it, so at 200 or 400 Hz it takes every 2nd or 4th tick.
constexpr uint16_t kLogHz = 100;
static_assert(kLoopHz % kLogHz == 0, "the log rate must divide the loop rate");
constexpr uint16_t kLogHeightHz = 10;  // the HGT record (docs/altitude.md)
static_assert(kLogHz % kLogHeightHz == 0 && kLogHz / kLogHeightHz <= 255, "HGT every whole number of log rows");

}  // namespace config
