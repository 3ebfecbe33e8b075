// SPDX-License-Identifier: BSD-3-Clause
// telemetry_crosscheck - the C++ half of the node-mavlink cross-check (crosscheck.js drives it).
//
//   telemetry_crosscheck table         the message table (id, lengths, CRC_EXTRA) as JSON
//   telemetry_crosscheck write FILE    encodes a set of messages into FILE (MAVLink 2 and 1) and
//                                      prints, as JSON, what each frame was given
//   telemetry_crosscheck read FILE     parses FILE and prints every decoded frame and the
//                                      parser's counters as JSON
// Field names are MAVLink's (snake case, one per array element as common.xml names them).
#include <stdio.h>
#include <string.h>

#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "frame_recorder.h"
#include "telemetry.h"

using nlohmann::json;
using namespace telemetry;

namespace {

using Out = telemetry_test::FrameRecorder;

void write_all(Out& o) {
  {
    const Heartbeat m = quadrotor_heartbeat(true, 0x00A1B2C3, MavState::kActive);
    o.add("HEARTBEAT", m,
          {{"custom_mode", m.custom_mode},
           {"type", m.type},
           {"autopilot", m.autopilot},
           {"base_mode", m.base_mode},
           {"system_status", m.system_status},
           {"mavlink_version", kMavlinkVersion}});
    const Heartbeat d = quadrotor_heartbeat(false, 0, MavState::kStandby);
    o.add("HEARTBEAT", d,
          {{"custom_mode", 0},
           {"type", d.type},
           {"autopilot", d.autopilot},
           {"base_mode", d.base_mode},
           {"system_status", d.system_status},
           {"mavlink_version", kMavlinkVersion}});
  }
  for (int variant = 0; variant < 2; ++variant) {
    SysStatus m = {};
    if (variant == 0) {
      m = {0x0020FC2F, 0x0020FC2D, 0x0000FC0F, 873, 11432, 1234, 25, 3, {1, 2, 3, 65535}, 87};
    } else {
      m.sensors_present = 0x2F;  // the rest zero: truncated to one byte
    }
    o.add("SYS_STATUS", m,
          {{"onboard_control_sensors_present", m.sensors_present},
           {"onboard_control_sensors_enabled", m.sensors_enabled},
           {"onboard_control_sensors_health", m.sensors_health},
           {"load", m.load_permille},
           {"voltage_battery", m.voltage_battery_mv},
           {"current_battery", m.current_battery_ca},
           {"drop_rate_comm", m.drop_rate_comm_centipercent},
           {"errors_comm", m.errors_comm},
           {"errors_count1", m.errors_count[0]},
           {"errors_count2", m.errors_count[1]},
           {"errors_count3", m.errors_count[2]},
           {"errors_count4", m.errors_count[3]},
           {"battery_remaining", m.battery_remaining_pct},
           {"onboard_control_sensors_present_extended", 0},
           {"onboard_control_sensors_enabled_extended", 0},
           {"onboard_control_sensors_health_extended", 0}});
  }
  {
    const Attitude m = {4000000001u, 0.1f, -0.25f, 3.1415927f, -1.5e-3f, 2.75f, -6.5f};
    o.add("ATTITUDE", m,
          {{"time_boot_ms", m.time_boot_ms},
           {"roll", m.roll_rad},
           {"pitch", m.pitch_rad},
           {"yaw", m.yaw_rad},
           {"rollspeed", m.rollspeed_rad_s},
           {"pitchspeed", m.pitchspeed_rad_s},
           {"yawspeed", m.yawspeed_rad_s}});
  }
  for (int variant = 0; variant < 2; ++variant) {
    GpsRawInt m = {1234567890123ull, 473977419, -1225319770, 488123, 120,   210,  1534, 35999, 3, 11,
                   535000,           1800,      2500,        300,    45000, 17999};
    if (variant == 1) {
      m.alt_ellipsoid_mm = 0;  // the extensions zero: a MAVLink 2 frame stops after satellites
      m.h_acc_mm = m.v_acc_mm = m.vel_acc_mm_s = m.hdg_acc_degE5 = 0;
      m.yaw_cdeg = 0;
    }
    o.add("GPS_RAW_INT", m,
          {{"time_usec", m.time_usec},
           {"lat", m.lat_e7},
           {"lon", m.lon_e7},
           {"alt", m.alt_mm},
           {"eph", m.eph},
           {"epv", m.epv},
           {"vel", m.vel_cm_s},
           {"cog", m.cog_cdeg},
           {"fix_type", m.fix_type},
           {"satellites_visible", m.satellites_visible},
           {"alt_ellipsoid", m.alt_ellipsoid_mm},
           {"h_acc", m.h_acc_mm},
           {"v_acc", m.v_acc_mm},
           {"vel_acc", m.vel_acc_mm_s},
           {"hdg_acc", m.hdg_acc_degE5},
           {"yaw", m.yaw_cdeg}});
  }
  {
    const GlobalPositionInt m = {123456, -338688000, 1512093000, -12000, 35400, -321, 1200, -45, 27099};
    o.add("GLOBAL_POSITION_INT", m,
          {{"time_boot_ms", m.time_boot_ms},
           {"lat", m.lat_e7},
           {"lon", m.lon_e7},
           {"alt", m.alt_mm},
           {"relative_alt", m.relative_alt_mm},
           {"vx", m.vx_cm_s},
           {"vy", m.vy_cm_s},
           {"vz", m.vz_cm_s},
           {"hdg", m.hdg_cdeg}});
  }
  {
    RcChannels m = {};
    m.time_boot_ms = 98765;
    json f = {{"time_boot_ms", m.time_boot_ms}};
    for (int i = 0; i < kRcChannelCount; ++i) {
      m.chan_raw_us[i] = i < 8 ? (uint16_t)(1000 + 111 * i) : (uint16_t)65535;
      f["chan" + std::to_string(i + 1) + "_raw"] = m.chan_raw_us[i];
    }
    m.chancount = 8;
    m.rssi = 255;
    f["chancount"] = m.chancount;
    f["rssi"] = m.rssi;
    o.add("RC_CHANNELS", m, f);
  }
  for (int variant = 0; variant < 2; ++variant) {
    ServoOutputRaw m = {};
    m.time_usec = 3000000123u;
    m.port = 1;
    json f = {{"time_usec", m.time_usec}, {"port", m.port}};
    for (int i = 0; i < kServoCount; ++i) {
      m.servo_raw_us[i] = (variant == 1 && i >= 8) ? (uint16_t)0 : (uint16_t)(1100 + 50 * i);
      f["servo" + std::to_string(i + 1) + "_raw"] = m.servo_raw_us[i];
    }
    o.add("SERVO_OUTPUT_RAW", m, f);
  }
  {
    Statustext m = {Severity::kWarning, "PREARM: throttle not low", false, 0, 0};
    o.add("STATUSTEXT", m, {{"severity", (int)m.severity}, {"text", m.text}, {"id", 0}, {"chunk_seq", 0}});
    const std::string fifty = "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMN";  // exactly 50
    const std::string longer = fifty + "cut off";
    m = {Severity::kCritical, longer.c_str(), false, 513, 2};
    o.add("STATUSTEXT", m, {{"severity", (int)m.severity}, {"text", fifty}, {"id", 513}, {"chunk_seq", 2}});
  }
  {
    ParamValue m = {"RATE_ROLL_KP", 0.0875f, kParamTypeReal32, 61, 12};
    o.add("PARAM_VALUE", m,
          {{"param_id", m.param_id},
           {"param_value", m.param_value},
           {"param_type", m.param_type},
           {"param_count", m.param_count},
           {"param_index", m.param_index}});
    m = {"ABCDEFGHIJKLMNOP", -12.5f, kParamTypeReal32, 61, 60};  // 16 characters: no NUL
    o.add("PARAM_VALUE", m,
          {{"param_id", m.param_id},
           {"param_value", m.param_value},
           {"param_type", m.param_type},
           {"param_count", m.param_count},
           {"param_index", m.param_index}});
  }
  {
    CommandAck m = {400, 4, 0, 0, 0, 0};  // MAV_CMD_COMPONENT_ARM_DISARM, MAV_RESULT_FAILED
    o.add("COMMAND_ACK", m,
          {{"command", m.command},
           {"result", m.result},
           {"progress", 0},
           {"result_param2", 0},
           {"target_system", 0},
           {"target_component", 0}});
    m = {520, 5, 50, -7, 255, 190};
    o.add("COMMAND_ACK", m,
          {{"command", m.command},
           {"result", m.result},
           {"progress", m.progress},
           {"result_param2", m.result_param2},
           {"target_system", m.target_system},
           {"target_component", m.target_component}});
  }
}

void write_mission(Out& o) {
  MissionCount c = {1, 190, 3, 0, 0};
  o.add("MISSION_COUNT", c,
        {{"target_system", c.target_system},
         {"target_component", c.target_component},
         {"count", c.count},
         {"mission_type", c.mission_type},
         {"opaque_id", c.opaque_id}});
  c = {255, 0, 65535, 2, 0xCAFEF00D};
  o.add("MISSION_COUNT", c,
        {{"target_system", c.target_system},
         {"target_component", c.target_component},
         {"count", c.count},
         {"mission_type", c.mission_type},
         {"opaque_id", c.opaque_id}});
  const MissionItemInt i = {255,       190,         2,      6, 16, 1, 1, {0.5f, 2.0f, -1.0f, 1.5707964f},
                            473977419, -1225319770, 12.25f, 0};
  o.add("MISSION_ITEM_INT", i,
        {{"target_system", i.target_system},
         {"target_component", i.target_component},
         {"seq", i.seq},
         {"frame", i.frame},
         {"command", i.command},
         {"current", i.current},
         {"autocontinue", i.autocontinue},
         {"param1", i.param[0]},
         {"param2", i.param[1]},
         {"param3", i.param[2]},
         {"param4", i.param[3]},
         {"x", i.x},
         {"y", i.y},
         {"z", i.z},
         {"mission_type", i.mission_type}});
  const MissionRequestInt r = {255, 190, 513, 0};
  o.add("MISSION_REQUEST_INT", r,
        {{"target_system", r.target_system},
         {"target_component", r.target_component},
         {"seq", r.seq},
         {"mission_type", r.mission_type}});
  const MissionAck a = {255, 190, 13, 1, 77};  // MAV_MISSION_INVALID_SEQUENCE
  o.add("MISSION_ACK", a,
        {{"target_system", a.target_system},
         {"target_component", a.target_component},
         {"type", a.type},
         {"mission_type", a.mission_type},
         {"opaque_id", a.opaque_id}});
  const MissionCurrent cur = {2, 3, 3, 1, 12345, 0, 0};
  o.add("MISSION_CURRENT", cur,
        {{"seq", cur.seq},
         {"total", cur.total},
         {"mission_state", cur.mission_state},
         {"mission_mode", cur.mission_mode},
         {"mission_id", cur.mission_id},
         {"fence_id", 0},
         {"rally_points_id", 0}});
  const MissionItemReached reached = {1};
  o.add("MISSION_ITEM_REACHED", reached, {{"seq", reached.seq}});
}

json decoded(const Frame& f) {
  json fields;
  const char* name = nullptr;
  ParamRequestList prl;
  ParamRequestRead prr;
  ParamSet ps;
  CommandLong cl;
  GcsHeartbeat hb;
  MissionCount mc;
  MissionItemInt mi;
  MissionRequestInt mr;
  MissionAck ma;
  MissionRequestList ml;
  MissionClearAll mca;
  if (decode(f, mc)) {
    name = "MISSION_COUNT";
    fields = {{"target_system", mc.target_system},
              {"target_component", mc.target_component},
              {"count", mc.count},
              {"mission_type", mc.mission_type},
              {"opaque_id", mc.opaque_id}};
  } else if (decode(f, mi)) {
    name = "MISSION_ITEM_INT";
    fields = {{"target_system", mi.target_system},
              {"target_component", mi.target_component},
              {"seq", mi.seq},
              {"frame", mi.frame},
              {"command", mi.command},
              {"current", mi.current},
              {"autocontinue", mi.autocontinue},
              {"x", mi.x},
              {"y", mi.y},
              {"z", mi.z},
              {"mission_type", mi.mission_type}};
    for (int i = 0; i < 4; ++i) fields["param" + std::to_string(i + 1)] = mi.param[i];
  } else if (decode(f, mr)) {
    name = "MISSION_REQUEST_INT";
    fields = {{"target_system", mr.target_system},
              {"target_component", mr.target_component},
              {"seq", mr.seq},
              {"mission_type", mr.mission_type}};
  } else if (decode(f, ma)) {
    name = "MISSION_ACK";
    fields = {{"target_system", ma.target_system},
              {"target_component", ma.target_component},
              {"type", ma.type},
              {"mission_type", ma.mission_type},
              {"opaque_id", ma.opaque_id}};
  } else if (decode(f, ml)) {
    name = "MISSION_REQUEST_LIST";
    fields = {{"target_system", ml.target_system},
              {"target_component", ml.target_component},
              {"mission_type", ml.mission_type}};
  } else if (decode(f, mca)) {
    name = "MISSION_CLEAR_ALL";
    fields = {{"target_system", mca.target_system},
              {"target_component", mca.target_component},
              {"mission_type", mca.mission_type}};
  } else if (decode(f, prl)) {
    name = "PARAM_REQUEST_LIST";
    fields = {{"target_system", prl.target_system}, {"target_component", prl.target_component}};
  } else if (decode(f, prr)) {
    name = "PARAM_REQUEST_READ";
    fields = {{"target_system", prr.target_system},
              {"target_component", prr.target_component},
              {"param_id", prr.param_id},
              {"param_index", prr.param_index}};
  } else if (decode(f, ps)) {
    name = "PARAM_SET";
    fields = {{"target_system", ps.target_system},
              {"target_component", ps.target_component},
              {"param_id", ps.param_id},
              {"param_value", ps.param_value},
              {"param_type", ps.param_type}};
  } else if (decode(f, cl)) {
    name = "COMMAND_LONG";
    fields = {{"target_system", cl.target_system},
              {"target_component", cl.target_component},
              {"command", cl.command},
              {"confirmation", cl.confirmation}};
    for (int i = 0; i < 7; ++i) fields["param" + std::to_string(i + 1)] = cl.param[i];
  } else if (decode(f, hb)) {
    name = "HEARTBEAT";
    fields = {{"type", hb.type},
              {"autopilot", hb.autopilot},
              {"base_mode", hb.base_mode},
              {"system_status", hb.system_status},
              {"mavlink_version", hb.mavlink_version},
              {"custom_mode", hb.custom_mode}};
  }
  json j = {{"msgid", f.message_id},
            {"version", f.version == Version::kV2 ? 2 : 1},
            {"seq", f.sequence},
            {"sysid", f.system_id},
            {"compid", f.component_id}};
  if (name) {
    j["name"] = name;
    j["fields"] = fields;
  }
  return j;
}

int usage() {
  std::cerr << "usage: telemetry_crosscheck table | write FILE | read FILE\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string cmd = argv[1];
  if (cmd == "table" && argc == 2) {
    json t = json::array();
    for (uint32_t id = 0; id < 256; ++id) {
      MessageInfo info;
      if (!message_info(id, &info)) continue;
      t.push_back({{"id", info.id},
                   {"base_length", info.base_length},
                   {"full_length", info.full_length},
                   {"crc_extra", info.crc_extra},
                   {"received", info.received == 1}});
    }
    std::cout << t.dump() << "\n";
    return 0;
  }
  if (argc != 3) return usage();
  if (cmd == "write") {
    Out o;
    o.sender.system_id = 1;
    o.sender.component_id = 1;
    o.sender.sequence = 250;  // wraps during the run
    write_all(o);
    write_mission(o);
    o.sender.version = Version::kV1;
    o.sender.system_id = 7;
    o.sender.component_id = 191;
    write_all(o);
    write_mission(o);
    std::ofstream out(argv[2], std::ios::binary);
    out.write((const char*)o.bytes.data(), (std::streamsize)o.bytes.size());
    if (!out) {
      std::cerr << "telemetry_crosscheck: cannot write " << argv[2] << "\n";
      return 1;
    }
    std::cout << o.frames.dump() << "\n";
    return 0;
  }
  if (cmd == "read") {
    std::ifstream in(argv[2], std::ios::binary);
    if (!in) {
      std::cerr << "telemetry_crosscheck: cannot read " << argv[2] << "\n";
      return 1;
    }
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    Parser p;
    json frames = json::array();
    for (uint8_t c : bytes) {
      if (p.feed(c)) frames.push_back(decoded(p.frame()));
    }
    const ParserStats& s = p.stats();
    std::cout << json{{"frames", frames},
                      {"stats",
                       {{"frames", s.frames},
                        {"bad_crc", s.bad_crc},
                        {"unknown_id", s.unknown_id},
                        {"bad_length", s.bad_length},
                        {"signed_frames", s.signed_frames},
                        {"bad_flags", s.bad_flags},
                        {"noise_bytes", s.noise_bytes}}}}
                     .dump()
              << "\n";
    return 0;
  }
  return usage();
}
