// SPDX-License-Identifier: BSD-3-Clause
// fake_craft.h - a small craft for quad-link's tests: a UDP port on 127.0.0.1 that answers the
// standard MAVLink parameter, mission and command protocols (as common.xml and mavlink.io
// describe them) with libs/telemetry's codecs, and loses or repeats chosen messages.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "link.h"
#include "telemetry.h"

namespace fake {

using namespace telemetry;
namespace mav = quadlink::mav;

class Craft {
 public:
  // Decides the fate of the n-th (from 0) outgoing message with this id: 0 send, 1 lose it,
  // 2 send it twice.
  std::function<int(uint32_t id, int n)> out_fate = [](uint32_t, int) { return 0; };
  // True: the n-th incoming message with this id is lost before the craft sees it.
  std::function<bool(uint32_t id, int n)> in_lost = [](uint32_t, int) { return false; };

  std::vector<std::pair<std::string, float>> params = {{"RATE_ROLL_KP", 0.08F},
                                                       {"RATE_ROLL_KI", 0.02F},
                                                       {"RATE_PITCH_KP", 0.08F},
                                                       {"BATT_LOW_V", 14.0F},
                                                       {"FS_TIMEOUT_S", 1.0F}};
  bool armed = false;
  bool refuse_arm = false;     // pre-arm checks fail: DENIED and a STATUSTEXT
  bool report_reached = true;  // after an accepted mission: MISSION_ITEM_REACHED for each item
  std::vector<MissionItemInt> mission;
  std::atomic<int> param_sets{0}, command_longs{0}, mission_items_in{0};
  std::vector<uint8_t> confirmations;  // COMMAND_LONG.confirmation as received

  Craft() {
    sock_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    ::bind(sock_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    ::getsockname(sock_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~Craft() {
    stop();
    ::close(sock_);
  }
  int port() const { return port_; }
  void start() {
    run_ = true;
    thread_ = std::thread([this] { loop(); });
  }
  void stop() {
    run_ = false;
    if (thread_.joinable()) thread_.join();
  }
  std::mutex mu;  // guards the fields above while the craft runs

 private:
  using Clock = std::chrono::steady_clock;

  template <typename M>
  void send(const M& m) {
    uint8_t f[kMaxFrameBytes];
    const uint8_t n = encode(sender_, m, f);
    const uint32_t id = f[0] == kStxV2 ? f[7] : f[5];
    const int fate = out_fate(id, out_count_[id]++);
    if (fate == 1 || !have_peer_) return;
    for (int i = 0; i < (fate == 2 ? 2 : 1); ++i) {
      ::sendto(sock_, f, n, 0, reinterpret_cast<sockaddr*>(&peer_), sizeof peer_);
    }
  }
  void send_text(Severity s, const char* text) {
    Statustext t{};
    t.severity = s;
    t.text = text;
    send(t);
  }
  void param_value(size_t i) {
    ParamValue v{};
    v.param_id = params[i].first.c_str();
    v.param_value = params[i].second;
    v.param_type = kParamTypeReal32;
    v.param_count = (uint16_t)params.size();
    v.param_index = (uint16_t)i;
    send(v);
  }
  int find(const char* name) const {
    for (size_t i = 0; i < params.size(); ++i) {
      if (params[i].first == name) return (int)i;
    }
    return -1;
  }
  void request_item() {
    MissionRequestInt r{};
    r.target_system = 255;
    r.target_component = 190;
    r.seq = (uint16_t)upload_.size();
    send(r);
    request_at_ = Clock::now();
  }

  void handle(const Frame& f) {
    std::lock_guard<std::mutex> lock(mu);
    ParamRequestList list;
    ParamRequestRead read;
    ParamSet set;
    CommandLong cmd;
    MissionCount count;
    MissionItemInt item;
    MissionAck ack;
    if (decode(f, list)) {
      for (size_t i = 0; i < params.size(); ++i) param_value(i);
    } else if (decode(f, read)) {
      const int i = read.param_index >= 0 ? read.param_index : find(read.param_id);
      if (i >= 0 && i < (int)params.size()) param_value((size_t)i);  // unknown: no answer (the spec)
    } else if (decode(f, set)) {
      ++param_sets;
      const int i = find(set.param_id);
      if (i < 0) return;
      if (std::string(set.param_id) == "BATT_LOW_V" && (set.param_value < 10 || set.param_value > 20)) {
        send_text(Severity::kWarning, "PARAM: BATT_LOW_V out of range 10..20");
      } else {
        params[(size_t)i].second = set.param_value;
      }
      param_value((size_t)i);  // the value now held: the new one, or the old one if refused
    } else if (decode(f, cmd)) {
      ++command_longs;
      confirmations.push_back(cmd.confirmation);
      CommandAck a{};
      a.command = cmd.command;
      a.target_system = f.system_id;
      a.target_component = f.component_id;
      if (cmd.command != mav::kCmdComponentArmDisarm) {
        a.result = (uint8_t)mav::Result::kUnsupported;
      } else if (cmd.param[0] == 1.0F && refuse_arm && cmd.param[1] != mav::kForceArmDisarmMagic) {
        send_text(Severity::kWarning, "PREARM: gyro-uncalibrated");
        a.result = (uint8_t)mav::Result::kDenied;
      } else {
        armed = cmd.param[0] == 1.0F;
        a.result = (uint8_t)mav::Result::kAccepted;
      }
      send(a);
    } else if (decode(f, count)) {
      upload_.clear();
      expected_ = count.count;
      uploading_ = true;
      if (expected_ == 0) {
        finish_upload();
      } else {
        request_item();
      }
    } else if (decode(f, item)) {
      ++mission_items_in;
      if (!uploading_) return;
      if (item.seq == upload_.size()) upload_.push_back(item);  // else a duplicate: ask again below
      if (upload_.size() == expected_) {
        finish_upload();
      } else {
        request_item();
      }
    } else if (decode(f, ack)) {
      uploading_ = false;  // the ground cancelled
      ++cancels_;
    }
  }
  void finish_upload() {
    uploading_ = false;
    mission = upload_;
    MissionAck a{};
    a.target_system = 255;
    a.target_component = 190;
    a.type = mav::kMissionAccepted;
    send(a);
    if (report_reached) {
      for (const MissionItemInt& m : mission) send(MissionItemReached{m.seq});
    }
  }

  void loop() {
    Parser parser;
    Clock::time_point next_hb = Clock::now();
    while (run_) {
      pollfd p{sock_, POLLIN, 0};
      ::poll(&p, 1, 10);
      uint8_t buf[1024];
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t n = ::recvfrom(sock_, buf, sizeof buf, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
      if (n > 0) {
        peer_ = from;
        have_peer_ = true;
        for (ssize_t i = 0; i < n; ++i) {
          if (!parser.feed(buf[i])) continue;
          const Frame& f = parser.frame();
          if (in_lost(f.message_id, in_count_[f.message_id]++)) continue;
          handle(f);
        }
      }
      std::lock_guard<std::mutex> lock(mu);
      if (Clock::now() >= next_hb) {
        next_hb = Clock::now() + std::chrono::milliseconds(200);
        send(quadrotor_heartbeat(armed, 1, armed ? MavState::kActive : MavState::kStandby));
        Attitude a{};
        a.roll_rad = 0.1F;
        send(a);
      }
      // The craft drives an upload: an item that did not come is asked for again.
      if (uploading_ && Clock::now() - request_at_ > std::chrono::milliseconds(300)) request_item();
    }
  }

  int sock_ = -1;
  int port_ = 0;
  std::thread thread_;
  std::atomic<bool> run_{false};
  Sender sender_;
  sockaddr_in peer_{};
  bool have_peer_ = false;
  std::map<uint32_t, int> out_count_, in_count_;
  std::vector<MissionItemInt> upload_;
  size_t expected_ = 0;
  bool uploading_ = false;
  int cancels_ = 0;
  Clock::time_point request_at_{};
};

}  // namespace fake
