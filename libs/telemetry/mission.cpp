// SPDX-License-Identifier: BSD-3-Clause
// mission.cpp - the mission protocol's payload codecs, fields in wire order (common.xml via
// mavlink-mappings; tests/telemetry cross-checks each against node-mavlink).
#include "telemetry.h"
#include "wire.h"

namespace telemetry {

using wire::Reader;
using wire::Writer;

uint8_t encode(Sender& s, const MissionCount& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.count);
  w.put(m.target_system);
  w.put(m.target_component);
  w.put(m.mission_type);
  w.put(m.opaque_id);
  return wire::finish(s, msg::kMissionCount, frame);
}

bool decode(const Frame& f, MissionCount& m) {
  if (f.message_id != msg::kMissionCount) return false;
  Reader r(f.payload);
  m.count = r.get<uint16_t>();
  m.target_system = r.get<uint8_t>();
  m.target_component = r.get<uint8_t>();
  m.mission_type = r.get<uint8_t>();
  m.opaque_id = r.get<uint32_t>();
  return true;
}

uint8_t encode(Sender& s, const MissionItemInt& m, uint8_t* frame) {
  Writer w(frame);
  for (uint8_t i = 0; i < 4; ++i) w.put(m.param[i]);
  w.put(m.x);
  w.put(m.y);
  w.put(m.z);
  w.put(m.seq);
  w.put(m.command);
  w.put(m.target_system);
  w.put(m.target_component);
  w.put(m.frame);
  w.put(m.current);
  w.put(m.autocontinue);
  w.put(m.mission_type);
  return wire::finish(s, msg::kMissionItemInt, frame);
}

bool decode(const Frame& f, MissionItemInt& m) {
  if (f.message_id != msg::kMissionItemInt) return false;
  Reader r(f.payload);
  for (uint8_t i = 0; i < 4; ++i) m.param[i] = r.get<float>();
  m.x = r.get<int32_t>();
  m.y = r.get<int32_t>();
  m.z = r.get<float>();
  m.seq = r.get<uint16_t>();
  m.command = r.get<uint16_t>();
  m.target_system = r.get<uint8_t>();
  m.target_component = r.get<uint8_t>();
  m.frame = r.get<uint8_t>();
  m.current = r.get<uint8_t>();
  m.autocontinue = r.get<uint8_t>();
  m.mission_type = r.get<uint8_t>();
  return true;
}

uint8_t encode(Sender& s, const MissionRequestInt& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.seq);
  w.put(m.target_system);
  w.put(m.target_component);
  w.put(m.mission_type);
  return wire::finish(s, msg::kMissionRequestInt, frame);
}

bool decode(const Frame& f, MissionRequestInt& m) {
  if (f.message_id != msg::kMissionRequestInt) return false;
  Reader r(f.payload);
  m.seq = r.get<uint16_t>();
  m.target_system = r.get<uint8_t>();
  m.target_component = r.get<uint8_t>();
  m.mission_type = r.get<uint8_t>();
  return true;
}

uint8_t encode(Sender& s, const MissionAck& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.target_system);
  w.put(m.target_component);
  w.put(m.type);
  w.put(m.mission_type);
  w.put(m.opaque_id);
  return wire::finish(s, msg::kMissionAck, frame);
}

bool decode(const Frame& f, MissionAck& m) {
  if (f.message_id != msg::kMissionAck) return false;
  Reader r(f.payload);
  m.target_system = r.get<uint8_t>();
  m.target_component = r.get<uint8_t>();
  m.type = r.get<uint8_t>();
  m.mission_type = r.get<uint8_t>();
  m.opaque_id = r.get<uint32_t>();
  return true;
}

namespace {

// MISSION_REQUEST_LIST and MISSION_CLEAR_ALL share their three fields.
template <typename M>
void read_target_and_type(const Frame& f, M& m) {
  Reader r(f.payload);
  m.target_system = r.get<uint8_t>();
  m.target_component = r.get<uint8_t>();
  m.mission_type = r.get<uint8_t>();
}

}  // namespace

bool decode(const Frame& f, MissionRequestList& m) {
  if (f.message_id != msg::kMissionRequestList) return false;
  read_target_and_type(f, m);
  return true;
}

bool decode(const Frame& f, MissionClearAll& m) {
  if (f.message_id != msg::kMissionClearAll) return false;
  read_target_and_type(f, m);
  return true;
}

uint8_t encode(Sender& s, const MissionCurrent& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.seq);
  w.put(m.total);
  w.put(m.mission_state);
  w.put(m.mission_mode);
  w.put(m.mission_id);
  w.put(m.fence_id);
  w.put(m.rally_points_id);
  return wire::finish(s, msg::kMissionCurrent, frame);
}

uint8_t encode(Sender& s, const MissionItemReached& m, uint8_t* frame) {
  Writer w(frame);
  w.put(m.seq);
  return wire::finish(s, msg::kMissionItemReached, frame);
}

}  // namespace telemetry
