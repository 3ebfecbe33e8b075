// SPDX-License-Identifier: BSD-3-Clause
// gcs.cpp - a scripted ground station over the MAVLink parameter, mission and command protocols.
//
// Every request is answered or re-sent: a request goes again when its answer has not come within
// timeout_s, at most `retries` times (the mission protocol's defaults, 1.5 s and 5; the
// parameter and command protocols name no figures, so the same are used). Answers are matched
// by what they answer (a parameter's name, a mission item's number, the command), so duplicates
// and late answers to an earlier try do no harm.
#include <poll.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include "cli_io.h"
#include "link.h"

namespace quadlink {

using namespace telemetry;

namespace {

constexpr uint16_t kUnsolicitedIndex = 0xFFFF;  // PARAM_VALUE after a PARAM_SET, outside a list

Clock::duration secs(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }

}  // namespace

std::string result_name(uint8_t r) {
  static const char* const kNames[] = {"ACCEPTED", "TEMPORARILY_REJECTED", "DENIED",   "UNSUPPORTED",
                                       "FAILED",   "IN_PROGRESS",          "CANCELLED"};
  return r < 7 ? std::string("MAV_RESULT_") + kNames[r] : "MAV_RESULT " + std::to_string(r);
}

std::string mission_result_name(uint8_t r) {
  static const char* const kNames[] = {"ACCEPTED",
                                       "ERROR",
                                       "UNSUPPORTED_FRAME",
                                       "UNSUPPORTED",
                                       "NO_SPACE",
                                       "INVALID",
                                       "INVALID_PARAM1",
                                       "INVALID_PARAM2",
                                       "INVALID_PARAM3",
                                       "INVALID_PARAM4",
                                       "INVALID_PARAM5_X",
                                       "INVALID_PARAM6_Y",
                                       "INVALID_PARAM7",
                                       "INVALID_SEQUENCE",
                                       "DENIED"};
  if (r < 15) return std::string("MAV_MISSION_") + kNames[r];
  if (r == mav::kMissionOperationCancelled) return "MAV_MISSION_OPERATION_CANCELLED";
  return "MAV_MISSION_RESULT " + std::to_string(r);
}

std::string format_param(const ParamValueIn& p) {
  char b[96];
  std::snprintf(b, sizeof b, "%-16s %.9g", p.param_id, (double)p.param_value);
  return b;
}

Gcs::Gcs(Endpoint& link, const GcsOptions& o, std::ostream& events) : link_(link), o_(o), events_(events) {
  sender_.system_id = o.system_id;
  sender_.component_id = o.component_id;
  target_system_ = o.target_system;
}

void Gcs::heartbeat_if_due() {
  const Clock::time_point now = Clock::now();
  if (now < next_heartbeat_) return;
  next_heartbeat_ = now + std::chrono::seconds(1);
  send(Heartbeat{0, kMavTypeGcs, mav::kAutopilotInvalid, 0, (uint8_t)MavState::kActive});
}

bool Gcs::take(const GroundFrame& f, const std::function<bool(const GroundFrame&)>& done) {
  if (target_system_ != 0 && f.system_id != target_system_) return false;
  const std::string event = view_.on_frame(f);
  if (!event.empty()) events_ << "quad-link: craft: " << event << "\n" << std::flush;
  if (target_system_ == 0 && view_.have_heartbeat) {
    target_system_ = view_.system_id;
    target_component_ = view_.component_id;
  }
  return done && done(f);
}

bool Gcs::one_pass(Clock::time_point until, const std::function<bool(const GroundFrame&)>& done) {
  // Frames that came in one read after the one a wait ended on are kept for the next wait.
  while (!pending_.empty()) {
    const GroundFrame f = pending_.front();
    pending_.pop_front();
    if (take(f, done)) return true;
  }
  heartbeat_if_due();
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
  pollfd p{link_.fd(), (short)(POLLIN | (link_.wants_write() ? POLLOUT : 0)), 0};
  ::poll(&p, 1, (int)std::max<long long>(0, std::min<long long>(left, 50)));
  if (link_.wants_write()) link_.flush();
  std::vector<uint8_t> buf;
  if (link_.read(&buf) == 0) return false;
  counter_.feed(buf.data(), buf.size(), [&](const GroundFrame& f) { pending_.push_back(f); });
  while (!pending_.empty()) {
    const GroundFrame f = pending_.front();
    pending_.pop_front();
    if (take(f, done)) return true;
  }
  return false;
}

void Gcs::pump(double seconds, const std::function<bool(const GroundFrame&)>& done) {
  const Clock::time_point until = Clock::now() + secs(seconds);
  while (Clock::now() < until) {
    if (one_pass(until, done)) return;
  }
}

bool Gcs::connect(double timeout_s) {
  bool heard = false;
  pump(timeout_s, [&](const GroundFrame&) { return heard = view_.have_heartbeat; });
  if (heard && view_.system_id == target_system_) target_component_ = view_.component_id;
  return heard;
}

ParamValueIn Gcs::param_exchange(const std::string& name, int index, const float* set_value) {
  const std::string what = name.empty() ? "parameter #" + std::to_string(index) : name;
  bool have = false;
  ParamValueIn got{};
  for (int attempt = 0; attempt <= o_.retries; ++attempt) {
    if (set_value) {
      ParamSet m{};
      m.target_system = target_system_;
      m.target_component = target_component_;
      std::strncpy(m.param_id, name.c_str(), kParamIdChars);
      m.param_value = *set_value;
      m.param_type = kParamTypeReal32;
      send(m);
    } else {
      ParamRequestRead m{};
      m.target_system = target_system_;
      m.target_component = target_component_;
      std::strncpy(m.param_id, name.c_str(), kParamIdChars);
      m.param_index = (int16_t)index;
      send(m);
    }
    bool matched = false;
    pump(o_.timeout_s, [&](const GroundFrame& f) {
      ParamValueIn v;
      if (!decode(f, v)) return false;
      const bool same = name.empty() ? v.param_index == index : name == v.param_id;
      if (!same) return false;
      got = v;
      have = true;
      // A set is done when the value comes back; a different value may still be a late answer
      // to an earlier request, so it is only taken as a refusal at the end of this try.
      matched = !set_value || std::memcmp(&v.param_value, set_value, sizeof(float)) == 0;
      return matched;
    });
    if (matched) return got;
    if (have && set_value) {
      char b[160];
      std::snprintf(b, sizeof b, "the craft refused %s = %.9g: it stays %.9g", name.c_str(), (double)*set_value,
                    (double)got.param_value);
      throw cli_io::Error(cli_io::kRefused, b);
    }
    if (attempt < o_.retries) events_ << "quad-link: no PARAM_VALUE for " << what << ", asking again\n";
  }
  throw cli_io::Error(cli_io::kBadInput, "no PARAM_VALUE for " + what + " after " + std::to_string(o_.retries + 1) +
                                             " tries (" + (name.empty() ? "" : "not a parameter of this craft, or ") +
                                             "the link is down)");
}

ParamValueIn Gcs::get_param(const std::string& name) {
  if (name.empty() || name.size() > kParamIdChars) {
    throw cli_io::CommandLineError("'" + cli_io::excerpt(name) + "' is not a parameter name (1..16 characters)");
  }
  return param_exchange(name, -1, nullptr);
}

ParamValueIn Gcs::set_param(const std::string& name, float value) {
  // It must exist (else exit 1 naming it) and be a float: this craft's parameters all are, and
  // the encoding of integer types in param_value differs between autopilots.
  const ParamValueIn now = get_param(name);
  if (now.param_type != kParamTypeReal32) {
    throw cli_io::Error(cli_io::kBadInput, name + " is of MAV_PARAM_TYPE " + std::to_string(now.param_type) +
                                               ": only REAL32 parameters are set by quad-link");
  }
  return param_exchange(name, -1, &value);
}

std::vector<ParamValueIn> Gcs::list_params() {
  std::map<uint16_t, ParamValueIn> got;
  int count = -1;
  for (int attempt = 0; attempt <= o_.retries && got.empty(); ++attempt) {
    send(ParamRequestList{target_system_, target_component_});
    // The list streams in; it is over when every index came or nothing came for timeout_s.
    for (;;) {
      bool fresh = false;
      pump(o_.timeout_s, [&](const GroundFrame& f) {
        ParamValueIn v;
        if (!decode(f, v) || v.param_index == kUnsolicitedIndex) return false;
        count = v.param_count;
        fresh = got.emplace(v.param_index, v).second || fresh;
        return fresh && (int)got.size() >= count;
      });
      if (!fresh || (int)got.size() >= count) break;
    }
  }
  if (got.empty()) {
    throw cli_io::Error(cli_io::kBadInput, "no PARAM_VALUE after " + std::to_string(o_.retries + 1) +
                                               " PARAM_REQUEST_LIST (the link is down?)");
  }
  // What the stream lost is asked for one by one (the parameter protocol's recovery).
  for (int i = 0; i < count; ++i) {
    if (got.count((uint16_t)i)) continue;
    events_ << "quad-link: parameter #" << i << " of " << count << " missing from the list, asking for it\n";
    got[(uint16_t)i] = param_exchange("", i, nullptr);
  }
  std::vector<ParamValueIn> out;
  for (const auto& kv : got) {
    if (kv.first < count) out.push_back(kv.second);
  }
  return out;
}

void Gcs::upload_mission(const std::vector<MissionItem>& items) {
  const uint16_t n = (uint16_t)items.size();
  const auto send_count = [&] {
    MissionCount c{};
    c.target_system = target_system_;
    c.target_component = target_component_;
    c.count = n;
    send(c);
  };
  const auto send_item = [&](uint16_t seq) {
    const MissionItem& it = items[seq];
    MissionItemInt m{};
    m.target_system = target_system_;
    m.target_component = target_component_;
    m.seq = seq;
    m.frame = it.frame;
    m.command = it.command;
    m.current = seq == 0 ? 1 : 0;
    m.autocontinue = it.autocontinue;
    for (int i = 0; i < 4; ++i) m.param[i] = it.param[i];
    m.x = it.lat_e7;
    m.y = it.lon_e7;
    m.z = it.alt_m;
    send(m);
  };
  send_count();
  int last_sent = -1;  // the last item sent (-1: only the count so far)
  bool last_item_sent = n == 0;
  int tries = 0;
  for (;;) {
    bool progress = false;
    bool acked = false;
    uint8_t ack_type = 0;
    pump(o_.timeout_s, [&](const GroundFrame& f) {
      MissionRequestInt r;
      MissionAck a;
      if (decode(f, r) && r.mission_type == 0 && r.seq < n) {
        send_item(r.seq);  // asked again (our item or its request lost): answered again
        if (r.seq != last_sent) events_ << "quad-link: mission item " << r.seq + 1 << " of " << n << " sent\n";
        last_sent = r.seq;
        if (r.seq == n - 1) last_item_sent = true;
        progress = true;
        return true;
      }
      if (decode(f, a) && a.mission_type == 0) {
        // An ACCEPTED before our last item went out answers an earlier upload: not ours.
        if (a.type == mav::kMissionAccepted && !last_item_sent) return false;
        acked = true;
        ack_type = a.type;
        return true;
      }
      return false;
    });
    if (acked && ack_type == mav::kMissionAccepted) return;
    if (acked) throw cli_io::Error(cli_io::kRefused, "the craft refused the mission: " + mission_result_name(ack_type));
    if (progress) {
      tries = 0;
      continue;
    }
    if (++tries > o_.retries) {
      MissionAck cancel{};
      cancel.target_system = target_system_;
      cancel.target_component = target_component_;
      cancel.type = mav::kMissionOperationCancelled;
      send(cancel);
      throw cli_io::Error(cli_io::kBadInput,
                          "mission upload: no answer from the craft after " + std::to_string(o_.retries + 1) +
                              " tries (" + (last_sent < 0 ? "MISSION_COUNT" : "item " + std::to_string(last_sent + 1)) +
                              "); cancelled");
    }
    if (last_sent < 0) {
      send_count();
    } else {
      send_item((uint16_t)last_sent);
    }
  }
}

CommandAck Gcs::arm(bool arm, bool force) {
  CommandLong c{};
  c.target_system = target_system_;
  c.target_component = target_component_;
  c.command = mav::kCmdComponentArmDisarm;
  c.param[0] = arm ? 1.0F : 0.0F;
  c.param[1] = force ? mav::kForceArmDisarmMagic : 0.0F;
  for (int attempt = 0; attempt <= o_.retries; ++attempt) {
    c.confirmation = (uint8_t)attempt;  // the command protocol: each re-send counts up
    send(c);
    bool answered = false, in_progress = true;
    CommandAck ack{};
    while (in_progress) {
      in_progress = false;
      pump(o_.timeout_s, [&](const GroundFrame& f) {
        if (!decode(f, ack) || ack.command != mav::kCmdComponentArmDisarm) return false;
        answered = true;
        return true;
      });
      if (answered && ack.result == (uint8_t)mav::Result::kInProgress) {
        answered = false;
        in_progress = true;  // the craft is at it: wait on without sending again
      }
    }
    if (answered) return ack;
  }
  throw cli_io::Error(cli_io::kBadInput, std::string("no COMMAND_ACK to ") + (arm ? "arm" : "disarm") + " after " +
                                             std::to_string(o_.retries + 1) + " tries");
}

}  // namespace quadlink
