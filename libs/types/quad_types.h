// SPDX-License-Identifier: BSD-3-Clause
// quad_types.h - the types every library speaks, with units on every field.
//
// Frames and signs (used throughout, and by the model and the simulator):
//   body frame: x forward, y right, z down (so z-up altitude is -z); roll, pitch, yaw are
//   right-handed about x, y, z: positive roll = right side down, positive pitch = nose up,
//   positive yaw = nose right. Earth frame: north, east, down.
// Receiver, mixer and ESC conventions are in their own libraries; these are only the carriers.
#pragma once

#include <stdint.h>

namespace quad {

struct Vec3f {
  float x;
  float y;
  float z;
};

// One IMU reading, already scaled to SI units and rotated into the body frame.
struct ImuSample {
  Vec3f accel_m_s2;  // specific force; about (0, 0, -9.81) when level and still
  Vec3f gyro_rad_s;  // body rates p, q, r
  Vec3f mag_gauss;   // magnetic field
  uint32_t t_us;     // clock::now_us() when the accelerometer/gyro burst was read
  uint8_t healthy;   // bit mask of SensorBit
};

enum SensorBit : uint8_t {
  kSensorAccel = 1u << 0,
  kSensorGyro = 1u << 1,
  kSensorMag = 1u << 2,
  kSensorBaro = 1u << 3,
  kSensorGps = 1u << 4,
};

// The estimated state a control law sees.
struct AttitudeState {
  float roll_rad;
  float pitch_rad;
  float yaw_rad;           // heading from north, (-pi, pi]
  float roll_rate_rad_s;   // p
  float pitch_rate_rad_s;  // q
  float yaw_rate_rad_s;    // r
  float altitude_m;        // above the start point, up positive
  float climb_rate_m_s;    // up positive
};

// What an attitude axis of Setpoints commands (Crazyflie's setpoint modes): the angle (the law
// closes an angle loop, the rate reference is zero) or the body rate (no angle loop).
enum class AxisMode : uint8_t { kAngle, kRate };
// What the vertical axis commands: the collective itself, or an altitude or a climb rate for a
// law with a vertical loop (collective is then its hover feed-forward). A law without one flies
// the collective in every vertical mode.
enum class VerticalMode : uint8_t { kCollective, kAltitude, kClimbRate };

// What the pilot (through the stick mapping) or the navigator asks for. The first four fields
// and the default modes are the sticks' angle mode ({roll, pitch, yaw rate, collective}
// initialisers keep meaning that); a field is used only in the mode that names it.
struct Setpoints {
  float roll_rad;  // angle setpoint, +-45 deg at full stick (AxisMode::kAngle)
  float pitch_rad;
  float yaw_rate_rad_s;        // +-135 deg/s at full stick (yaw_mode kRate)
  float collective;            // 0..1 throttle
  float roll_rate_rad_s = 0;   // roll_mode kRate
  float pitch_rate_rad_s = 0;  // pitch_mode kRate
  float yaw_rad = 0;           // heading from north, (-pi, pi] (yaw_mode kAngle)
  float altitude_m = 0;        // vertical_mode kAltitude: above the start point, up positive
  float climb_rate_m_s = 0;    // vertical_mode kClimbRate: up positive
  AxisMode roll_mode = AxisMode::kAngle;
  AxisMode pitch_mode = AxisMode::kAngle;
  AxisMode yaw_mode = AxisMode::kRate;
  VerticalMode vertical_mode = VerticalMode::kCollective;
};

// The four virtual commands U1..U4 of the paper's Eq. (2), normalized: collective 0..1, the
// torques -1..1 of the mixer's authority.
struct VirtualCommands {
  float collective;  // U1
  float roll;        // U2
  float pitch;       // U3
  float yaw;         // U4
};

constexpr uint8_t kMotorCount = 4;
constexpr uint8_t kReceiverChannels = 7;

// ESC pulse widths in microseconds, motor 1..4 of the paper (front right CW, rear right CCW,
// rear left CW, front left CCW) at index 0..3.
struct MotorPulses {
  uint16_t pulse_us[kMotorCount];
};

// Receiver channels 1..7 at index 0..6: throttle, roll, pitch, yaw, script trigger, kill,
// altitude hold (a seventh channel; silent on a six-channel receiver).
struct ReceiverPulses {
  uint16_t pulse_us[kReceiverChannels];
  uint8_t fresh;  // bit n: channel n had a new pulse since the last read
  uint32_t t_us;  // clock::now_us() of the newest pulse
};

// ---- barometer (libs/imu, BMP085) ----------------------------------------------------------
// One compensated barometer reading. The BMP085 converts in milliseconds, so these arrive at
// their own rate (about 25-33 Hz), not with every ImuSample.
struct BaroSample {
  float pressure_pa;
  float temperature_c;
  uint32_t t_us;  // clock::now_us() of the loop that read the pressure conversion
};

}  // namespace quad
