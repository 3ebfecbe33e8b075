// SPDX-License-Identifier: BSD-3-Clause
// messages.cpp - payload codecs. Each writes or reads the fields in MAVLink's wire order (sorted
// by type size, largest first; extension fields after, in declaration order), as common.xml via
// mavlink-mappings gives it; tests/telemetry checks every field against node-mavlink.
#include <string.h>

#include "hal/progmem.h"
#include "quad_types.h"
#include "telemetry.h"
#include "wire.h"

namespace telemetry {

namespace wire {

void Writer::text(const char* s, uint8_t n, bool in_flash) {
  uint8_t i = 0;
  for (; i < n; ++i) {
    const char c = in_flash ? (char)pgm_read_byte(s + i) : s[i];
    if (c == '\0') break;
    p[i] = (uint8_t)c;
  }
  memset(p + i, 0, (size_t)(n - i));
  p += n;
}

}  // namespace wire

using wire::Reader;
using wire::Writer;

Heartbeat quadrotor_heartbeat(bool armed, uint32_t custom_mode, MavState state) {
  Heartbeat h;
  h.custom_mode = custom_mode;
  h.type = kMavTypeQuadrotor;
  h.autopilot = kMavAutopilotGeneric;
  h.base_mode = (uint8_t)(kModeFlagCustomModeEnabled | kModeFlagStabilizeEnabled | kModeFlagManualInputEnabled |
                          (armed ? kModeFlagSafetyArmed : 0));
  h.system_status = (uint8_t)state;
  return h;
}

MavState mav_state(const CraftStatus& c) {
  if (!c.gyro_calibrated) return MavState::kBoot;
  if (c.failsafe) return MavState::kCritical;
  return c.armed ? MavState::kActive : MavState::kStandby;
}

namespace {

// quad::SensorBit to MAV_SYS_STATUS_SENSOR.
uint32_t sensor_bits(uint8_t quad_bits) {
  uint32_t m = 0;
  if (quad_bits & quad::kSensorAccel) m |= kSensor3dAccel;
  if (quad_bits & quad::kSensorGyro) m |= kSensor3dGyro;
  if (quad_bits & quad::kSensorMag) m |= kSensor3dMag;
  if (quad_bits & quad::kSensorBaro) m |= kSensorAbsolutePressure;
  if (quad_bits & quad::kSensorGps) m |= kSensorGps;
  return m;
}

}  // namespace

SysStatus sys_status(const CraftStatus& c) {
  SysStatus m = {};
  const uint32_t always = kSensorMotorOutputs | kSensorRcReceiver | kSensorAhrs | kSensorBattery;
  m.sensors_present = sensor_bits(c.sensors_present) | always;
  m.sensors_enabled = m.sensors_present;
  m.sensors_health = sensor_bits(c.sensors_healthy & c.sensors_present) | kSensorMotorOutputs | kSensorBattery |
                     (c.rc_link ? kSensorRcReceiver : 0) | (c.gyro_calibrated ? kSensorAhrs : 0);
  m.load_permille = c.load_permille > 1000 ? (uint16_t)1000 : c.load_permille;
  const float mv = c.battery_v * 1000.0f;
  m.voltage_battery_mv = mv <= 0.0f ? (uint16_t)0 : mv >= 65534.0f ? (uint16_t)65534 : (uint16_t)(mv + 0.5f);
  m.current_battery_ca = -1;  // no current sensor on this craft
  m.errors_comm = c.errors_comm;
  m.battery_remaining_pct = c.battery_remaining_pct;
  return m;
}

uint8_t encode(Sender& s, const Heartbeat& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.custom_mode);
  w.put(m.type);
  w.put(m.autopilot);
  w.put(m.base_mode);
  w.put(m.system_status);
  w.put(kMavlinkVersion);
  return wire::finish(s, msg::kHeartbeat, frame);
}

uint8_t encode(Sender& s, const SysStatus& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.sensors_present);
  w.put(m.sensors_enabled);
  w.put(m.sensors_health);
  w.put(m.load_permille);
  w.put(m.voltage_battery_mv);
  w.put(m.current_battery_ca);
  w.put(m.drop_rate_comm_centipercent);
  w.put(m.errors_comm);
  for (uint8_t i = 0; i < 4; ++i) w.put(m.errors_count[i]);
  w.put(m.battery_remaining_pct);
  // Extensions: the sensor bits beyond 32 (none on this craft).
  w.put((uint32_t)0);
  w.put((uint32_t)0);
  w.put((uint32_t)0);
  return wire::finish(s, msg::kSysStatus, frame);
}

uint8_t encode(Sender& s, const Attitude& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.time_boot_ms);
  w.put(m.roll_rad);
  w.put(m.pitch_rad);
  w.put(m.yaw_rad);
  w.put(m.rollspeed_rad_s);
  w.put(m.pitchspeed_rad_s);
  w.put(m.yawspeed_rad_s);
  return wire::finish(s, msg::kAttitude, frame);
}

uint8_t encode(Sender& s, const GpsRawInt& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.time_usec);
  w.put(m.lat_e7);
  w.put(m.lon_e7);
  w.put(m.alt_mm);
  w.put(m.eph);
  w.put(m.epv);
  w.put(m.vel_cm_s);
  w.put(m.cog_cdeg);
  w.put(m.fix_type);
  w.put(m.satellites_visible);
  w.put(m.alt_ellipsoid_mm);
  w.put(m.h_acc_mm);
  w.put(m.v_acc_mm);
  w.put(m.vel_acc_mm_s);
  w.put(m.hdg_acc_degE5);
  w.put(m.yaw_cdeg);
  return wire::finish(s, msg::kGpsRawInt, frame);
}

uint8_t encode(Sender& s, const GlobalPositionInt& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.time_boot_ms);
  w.put(m.lat_e7);
  w.put(m.lon_e7);
  w.put(m.alt_mm);
  w.put(m.relative_alt_mm);
  w.put(m.vx_cm_s);
  w.put(m.vy_cm_s);
  w.put(m.vz_cm_s);
  w.put(m.hdg_cdeg);
  return wire::finish(s, msg::kGlobalPositionInt, frame);
}

uint8_t encode(Sender& s, const RcChannels& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.time_boot_ms);
  for (uint8_t i = 0; i < kRcChannelCount; ++i) w.put(m.chan_raw_us[i]);
  w.put(m.chancount);
  w.put(m.rssi);
  return wire::finish(s, msg::kRcChannels, frame);
}

uint8_t encode(Sender& s, const ServoOutputRaw& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.time_usec);
  for (uint8_t i = 0; i < 8; ++i) w.put(m.servo_raw_us[i]);
  w.put(m.port);
  for (uint8_t i = 8; i < kServoCount; ++i) w.put(m.servo_raw_us[i]);
  return wire::finish(s, msg::kServoOutputRaw, frame);
}

uint8_t encode(Sender& s, const Statustext& m, uint8_t* frame) {
  Writer w(frame);
  w.put((uint8_t)m.severity);
  w.text(m.text, kStatustextChars, m.text_in_flash);
  w.put(m.id);
  w.put(m.chunk_seq);
  return wire::finish(s, msg::kStatustext, frame);
}

uint8_t encode(Sender& s, const ParamValue& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.param_value);
  w.put(m.param_count);
  w.put(m.param_index);
  w.text(m.param_id, kParamIdChars, false);
  w.put(m.param_type);
  return wire::finish(s, msg::kParamValue, frame);
}

uint8_t encode(Sender& s, const CommandAck& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.command);
  w.put(m.result);
  w.put(m.progress);
  w.put(m.result_param2);
  w.put(m.target_system);
  w.put(m.target_component);
  return wire::finish(s, msg::kCommandAck, frame);
}

// ---- decoders -----------------------------------------------------------------------------------

bool decode(const Frame& f, ParamRequestList& m) {
  if (f.message_id != msg::kParamRequestList) return false;
  Reader r(f.payload);
  m.target_system = r.get<uint8_t>();
  m.target_component = r.get<uint8_t>();
  return true;
}

bool decode(const Frame& f, ParamRequestRead& m) {
  if (f.message_id != msg::kParamRequestRead) return false;
  Reader r(f.payload);
  m.param_index = r.get<int16_t>();
  m.target_system = r.get<uint8_t>();
  m.target_component = r.get<uint8_t>();
  r.text(m.param_id, kParamIdChars);
  return true;
}

bool decode(const Frame& f, ParamSet& m) {
  if (f.message_id != msg::kParamSet) return false;
  Reader r(f.payload);
  m.param_value = r.get<float>();
  m.target_system = r.get<uint8_t>();
  m.target_component = r.get<uint8_t>();
  r.text(m.param_id, kParamIdChars);
  m.param_type = r.get<uint8_t>();
  return true;
}

bool decode(const Frame& f, CommandLong& m) {
  if (f.message_id != msg::kCommandLong) return false;
  Reader r(f.payload);
  for (uint8_t i = 0; i < 7; ++i) m.param[i] = r.get<float>();
  m.command = r.get<uint16_t>();
  m.target_system = r.get<uint8_t>();
  m.target_component = r.get<uint8_t>();
  m.confirmation = r.get<uint8_t>();
  return true;
}

bool decode(const Frame& f, GcsHeartbeat& m) {
  if (f.message_id != msg::kHeartbeat) return false;
  Reader r(f.payload);
  m.custom_mode = r.get<uint32_t>();
  m.type = r.get<uint8_t>();
  m.autopilot = r.get<uint8_t>();
  m.base_mode = r.get<uint8_t>();
  m.system_status = r.get<uint8_t>();
  m.mavlink_version = r.get<uint8_t>();
  return true;
}

}  // namespace telemetry
