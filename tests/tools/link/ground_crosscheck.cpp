// SPDX-License-Identifier: BSD-3-Clause
// ground_crosscheck - the C++ half of the node-mavlink cross-check of the ground station's side of
// libs/telemetry (ground.h; tests/telemetry/node/ground_crosscheck.js drives it).
//
//   ground_crosscheck table        the ground-only message table (id, lengths, CRC_EXTRA) as JSON
//   ground_crosscheck write FILE   encodes what a ground station sends into FILE (MAVLink 2 and 1)
//                                  and prints, as JSON, what each frame was given
//   ground_crosscheck read FILE    GroundParser over FILE: every frame, decoded where ground.h
//                                  decodes it, and the parser's counters, as JSON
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
  o.add("PARAM_REQUEST_LIST", ParamRequestList{1, 1}, {{"target_system", 1}, {"target_component", 1}});
  o.add("PARAM_REQUEST_READ", ParamRequestRead{1, 0, "RATE_ROLL_KP", -1},
        {{"target_system", 1}, {"target_component", 0}, {"param_id", "RATE_ROLL_KP"}, {"param_index", -1}});
  o.add("PARAM_REQUEST_READ", ParamRequestRead{7, 1, "", 513},
        {{"target_system", 7}, {"target_component", 1}, {"param_id", ""}, {"param_index", 513}});
  const ParamSet set{1, 1, "ABCDEFGHIJKLMNOP", 0.0875F, kParamTypeReal32};
  o.add("PARAM_SET", set,
        {{"target_system", 1},
         {"target_component", 1},
         {"param_id", "ABCDEFGHIJKLMNOP"},
         {"param_value", set.param_value},
         {"param_type", kParamTypeReal32}});
  CommandLong c{};
  c.target_system = 1;
  c.target_component = 1;
  c.command = 400;  // MAV_CMD_COMPONENT_ARM_DISARM
  c.confirmation = 3;
  c.param[0] = 1.0F;
  c.param[1] = 21196.0F;  // force
  c.param[2] = -0.5F;
  c.param[6] = 3.25F;
  json cf = {{"target_system", 1}, {"target_component", 1}, {"command", 400}, {"confirmation", 3}};
  for (int i = 0; i < 7; ++i) cf["param" + std::to_string(i + 1)] = c.param[i];
  o.add("COMMAND_LONG", c, cf);
  o.add("MISSION_CLEAR_ALL", MissionClearAll{1, 1, 0},
        {{"target_system", 1}, {"target_component", 1}, {"mission_type", 0}});
  o.add("HEARTBEAT", Heartbeat{0, kMavTypeGcs, 8, 0, (uint8_t)MavState::kActive},
        {{"custom_mode", 0},
         {"type", kMavTypeGcs},
         {"autopilot", 8},
         {"base_mode", 0},
         {"system_status", 4},
         {"mavlink_version", kMavlinkVersion}});
}

json fields_of(const GroundFrame& f) {
  GcsHeartbeat hb;
  SysStatus st;
  Attitude at;
  GpsRawInt gps;
  GlobalPositionInt pos;
  ParamValueIn pv;
  CommandAck ack;
  StatustextIn text;
  MissionCurrent cur;
  MissionItemReached reached;
  MissionRequestInt req;
  MissionAck mack;
  if (decode(f, hb)) {
    return {{"custom_mode", hb.custom_mode},     {"type", hb.type},
            {"autopilot", hb.autopilot},         {"base_mode", hb.base_mode},
            {"system_status", hb.system_status}, {"mavlink_version", hb.mavlink_version}};
  }
  if (decode(f, st)) {
    return {{"onboard_control_sensors_present", st.sensors_present},
            {"onboard_control_sensors_enabled", st.sensors_enabled},
            {"onboard_control_sensors_health", st.sensors_health},
            {"load", st.load_permille},
            {"voltage_battery", st.voltage_battery_mv},
            {"current_battery", st.current_battery_ca},
            {"drop_rate_comm", st.drop_rate_comm_centipercent},
            {"errors_comm", st.errors_comm},
            {"errors_count1", st.errors_count[0]},
            {"errors_count2", st.errors_count[1]},
            {"errors_count3", st.errors_count[2]},
            {"errors_count4", st.errors_count[3]},
            {"battery_remaining", st.battery_remaining_pct}};
  }
  if (decode(f, at)) {
    return {{"time_boot_ms", at.time_boot_ms}, {"roll", at.roll_rad},
            {"pitch", at.pitch_rad},           {"yaw", at.yaw_rad},
            {"rollspeed", at.rollspeed_rad_s}, {"pitchspeed", at.pitchspeed_rad_s},
            {"yawspeed", at.yawspeed_rad_s}};
  }
  if (decode(f, gps)) {
    return {{"time_usec", gps.time_usec},
            {"lat", gps.lat_e7},
            {"lon", gps.lon_e7},
            {"alt", gps.alt_mm},
            {"eph", gps.eph},
            {"epv", gps.epv},
            {"vel", gps.vel_cm_s},
            {"cog", gps.cog_cdeg},
            {"fix_type", gps.fix_type},
            {"satellites_visible", gps.satellites_visible},
            {"alt_ellipsoid", gps.alt_ellipsoid_mm},
            {"h_acc", gps.h_acc_mm},
            {"v_acc", gps.v_acc_mm},
            {"vel_acc", gps.vel_acc_mm_s},
            {"hdg_acc", gps.hdg_acc_degE5},
            {"yaw", gps.yaw_cdeg}};
  }
  if (decode(f, pos)) {
    return {{"time_boot_ms", pos.time_boot_ms},
            {"lat", pos.lat_e7},
            {"lon", pos.lon_e7},
            {"alt", pos.alt_mm},
            {"relative_alt", pos.relative_alt_mm},
            {"vx", pos.vx_cm_s},
            {"vy", pos.vy_cm_s},
            {"vz", pos.vz_cm_s},
            {"hdg", pos.hdg_cdeg}};
  }
  if (decode(f, pv)) {
    return {{"param_id", pv.param_id},
            {"param_value", pv.param_value},
            {"param_type", pv.param_type},
            {"param_count", pv.param_count},
            {"param_index", pv.param_index}};
  }
  if (decode(f, ack)) {
    return {{"command", ack.command},
            {"result", ack.result},
            {"progress", ack.progress},
            {"result_param2", ack.result_param2},
            {"target_system", ack.target_system},
            {"target_component", ack.target_component}};
  }
  if (decode(f, text)) {
    return {{"severity", text.severity}, {"text", text.text}, {"id", text.id}, {"chunk_seq", text.chunk_seq}};
  }
  if (decode(f, cur)) {
    return {{"seq", cur.seq},
            {"total", cur.total},
            {"mission_state", cur.mission_state},
            {"mission_mode", cur.mission_mode},
            {"mission_id", cur.mission_id},
            {"fence_id", cur.fence_id},
            {"rally_points_id", cur.rally_points_id}};
  }
  if (decode(f, reached)) return {{"seq", reached.seq}};
  if (decode(f, req)) {
    return {{"seq", req.seq},
            {"target_system", req.target_system},
            {"target_component", req.target_component},
            {"mission_type", req.mission_type}};
  }
  if (decode(f, mack)) {
    return {{"target_system", mack.target_system},
            {"target_component", mack.target_component},
            {"type", mack.type},
            {"mission_type", mack.mission_type},
            {"opaque_id", mack.opaque_id}};
  }
  return nullptr;
}

int usage() {
  std::cerr << "usage: ground_crosscheck table | write FILE | read FILE\n";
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
      if (message_info(id, &info) || !ground_message_info(id, &info)) continue;
      t.push_back({{"id", info.id},
                   {"base_length", info.base_length},
                   {"full_length", info.full_length},
                   {"crc_extra", info.crc_extra}});
    }
    std::cout << t.dump() << "\n";
    return 0;
  }
  if (argc != 3) return usage();
  if (cmd == "write") {
    Out o;
    o.sender.system_id = 255;
    o.sender.component_id = 190;
    o.sender.sequence = 252;  // wraps during the run
    write_all(o);
    o.sender.version = Version::kV1;
    write_all(o);
    std::ofstream out(argv[2], std::ios::binary);
    out.write((const char*)o.bytes.data(), (std::streamsize)o.bytes.size());
    if (!out) return 1;
    std::cout << o.frames.dump() << "\n";
    return 0;
  }
  if (cmd == "read") {
    std::ifstream in(argv[2], std::ios::binary);
    if (!in) return 1;
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    GroundParser p;
    json frames = json::array();
    for (uint8_t c : bytes) {
      if (!p.feed(c)) continue;
      const GroundFrame& f = p.frame();
      frames.push_back({{"msgid", f.message_id},
                        {"seq", f.sequence},
                        {"sysid", f.system_id},
                        {"compid", f.component_id},
                        {"version", f.version == Version::kV2 ? 2 : 1},
                        {"checked", f.checked},
                        {"fields", fields_of(f)}});
    }
    const GroundParserStats& s = p.stats();
    std::cout << json{{"frames", frames},
                      {"stats",
                       {{"frames", s.frames},
                        {"unchecked", s.unchecked},
                        {"bad_crc", s.bad_crc},
                        {"bad_length", s.bad_length},
                        {"signed_frames", s.signed_frames},
                        {"noise_bytes", s.noise_bytes}}}}
                     .dump()
              << "\n";
    return 0;
  }
  return usage();
}
