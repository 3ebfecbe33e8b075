// SPDX-License-Identifier: BSD-3-Clause
// flight.h - the flight pipeline wired from the libraries: the tasks app.cpp's table (kTasks) runs.
//
// One 100 Hz iteration, in table order:
//   sensors: IMU fetch -> gyro calibration (start-up) or estimator -> attitude state
//   radio:   pulse capture -> receiver (validity, link) -> kill/script switches -> stick setpoints
//            (channel 6 is read from its own pulses whatever the sticks do)
//   control: arming/failsafe supervisor -> setpoints (pilot, failsafe, navigator, script)
//            -> control law (control::ActiveLaw) -> script on U -> mixer -> ESC pulses
//   (height: sensors feeds the vertical estimator; control runs altitude hold (channel 7), the
//   failsafe's climb-rate stages, the landing detector and the hover learning; libs/altitude)
//   gps:     USART2 bytes -> NMEA parser -> Kalman position update
//   calibration: console commands and stick gestures -> calibration::Session (which sees the
//            raw IMU sample in the sensors task, before calibration::Corrector) -> EEPROM record
// and at 10 Hz the navigator (Kalman predict with earth-frame acceleration, mission steering) and
// the battery monitor (ADC0). Every iteration ends with the reset record refreshed.
#pragma once

#include <stdint.h>

#include "battery.h"
#include "calibration.h"
#include "quad_types.h"
#include "receiver.h"
#include "safety.h"

namespace flight {

// First thing after reset (before the banner): reads the reset record the previous run left in
// retained RAM and decides what kind of reset this was and whether to come back armed.
void recall_reset();
safety::ResetKind reset_kind();
// After the HAL is up (clock, UARTs, ESC outputs, pulse capture) and interrupts are on.
// Initialises the IMU (prints what failed on the console), the ADC and the control law
// (self-test); after a watchdog reset in flight, re-arms from the record (and says so).
void init();

// Called by app.cpp at the top of every iteration: the loop's millisecond clock.
void begin_iteration(uint32_t now_ms);
// Called by app.cpp after every iteration: whether the loop kept its period lately.
void set_loop_healthy(bool healthy);

void sensors_task();
void radio_task();
void control_task();
void gps_task();
void nav_task();
void led_task();
void battery_task();
void calibration_task();
// Starts a field calibration procedure as the console and the gestures do (MAVLink's
// PREFLIGHT_CALIBRATION): its working memory lent by the SD log, then Session::start(). True: it
// started; the console says why not.
bool start_calibration(calibration::Procedure p);

// What the status report shows (and the log records).
struct Status {
  safety::State state;
  uint32_t last_refusal;  // safety::Condition bits that blocked the last arm request
  uint16_t failsafes;
  safety::Reason failsafe_reason;  // what started the current failsafe (kNone outside one)
  safety::Reason last_reason;      // why the last state change happened (e.g. kTumble, kLanded)
  safety::Source source;           // who flies: pilot, failsafe, script, navigator
  uint8_t imu_healthy;             // quad::SensorBit
  uint8_t sensors_lost;            // quad::SensorBit: healthy earlier, not now
  uint16_t imu_recoveries;
  bool gyro_calibrated;  // the gyro bias is known (calibrated or restored)
  bool rc_link;
  bool rc_throttle_failsafe;               // the receiver signals its failsafe through the throttle value
  bool kill_channel_ok;                    // channel 6's own pulses alive
  receiver::Switch::Position kill_switch;  // kOff = kill
  bool script_active;
  float battery_v;  // filtered pack voltage
  battery::Level battery_level;
  safety::ResetKind reset_cause;
  uint8_t watchdog_recoveries;  // armed again after a watchdog reset, since the last power-on
  quad::AttitudeState attitude;
  quad::MotorPulses pulses;
  bool gps_fix;
  uint8_t gps_satellites;
  uint16_t gps_failed_checksums;
  bool position_valid;
  float north_m, east_m;
  float height_m;  // vertical estimate (libs/altitude), above the take-off point
  float climb_rate_m_s;
  bool height_valid;         // barometer heard within the coast time
  bool alt_hold;             // altitude hold (channel 7) flying
  bool landed;               // the landing detector
  float hover_collective;    // learnt in flight
  uint8_t calibration_done;  // calibration::Done bits of the stored record
  bool calibrating;          // a calibration procedure runs
  bool calibration_saving;   // the record is being written to the EEPROM
};
Status status();

// What the flight log records of the last iteration beyond status() (firmware/log_task.cpp).
struct Telemetry {
  quad::Setpoints setpoints;       // what the law was given (script and failsafe included)
  quad::VirtualCommands commands;  // U1..U4 after the script
  float script;                    // the chirp or doublet signal this iteration (0 when off)
  uint8_t script_kind;             // programme::Kind of the running item (0: none)
  uint8_t script_axis;             // chirp::Axis of the running chirp or doublet (0 otherwise)
  uint8_t script_item;             // index of the last item started in config::kProgramme
  quad::Vec3f accel_m_s2;
  quad::ReceiverPulses receiver;
  bool gps_fix;
  uint32_t gps_fix_time_of_day_ms;  // changes with every new fix
  int32_t lat_e7, lon_e7, altitude_mm;
  uint16_t speed_cm_s, course_cdeg, hdop_e2;
  uint8_t satellites, fix_quality;
};
Telemetry telemetry();

}  // namespace flight
