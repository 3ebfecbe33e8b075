// SPDX-License-Identifier: BSD-3-Clause
// link.h - quad-link: the ground end of the MAVLink telemetry link (docs/telemetry.md, "quad-link").
//
//   - Endpoint: the craft's or a ground station's end of the wire: a serial port (the ground
//     XBee, raw termios), a UDP peer we send to first (quad-sitl's --udp port, QGroundControl's
//     14550), or a UDP port we listen on and answer the last sender (what QGroundControl does).
//     Every read and write is non-blocking; what a full serial queue cannot take is dropped whole
//     and counted, never torn and never waited for.
//   - LinkCounter: frames, bad CRCs, noise and sequence gaps (loss) of one direction.
//   - bridge(): serial (or quad-sitl's UDP) <-> UDP ground stations, bytes passed on unchanged.
//   - CraftView: what the craft last said (attitude, armed state and mode, battery, GPS, texts),
//     rendered by `quad-link watch`.
//   - Gcs: a scripted ground station: parameters, mission upload, arm/disarm, following the
//     MAVLink parameter, mission and command protocols with timeouts and retries.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "telemetry.h"

namespace quadlink {

// MAVLink enumeration values the ground side uses (common.xml).
namespace mav {
constexpr uint16_t kCmdComponentArmDisarm = 400;  // MAV_CMD_COMPONENT_ARM_DISARM
constexpr float kForceArmDisarmMagic = 21196.0F;  // its param2 to force (common.xml)
enum class Result : uint8_t {                     // MAV_RESULT
  kAccepted = 0,
  kTemporarilyRejected = 1,
  kDenied = 2,
  kUnsupported = 3,
  kFailed = 4,
  kInProgress = 5,
  kCancelled = 6,
};
constexpr uint8_t kMissionAccepted = 0;             // MAV_MISSION_ACCEPTED
constexpr uint8_t kMissionOperationCancelled = 24;  // MAV_MISSION_OPERATION_CANCELLED
constexpr uint8_t kFrameGlobalRelativeAlt = 3;      // MAV_FRAME_GLOBAL_RELATIVE_ALT
constexpr uint16_t kCmdNavWaypoint = 16;            // MAV_CMD_NAV_WAYPOINT
constexpr uint8_t kCompIdUdpBridge = 240;           // MAV_COMP_ID_UDP_BRIDGE
constexpr uint8_t kAutopilotInvalid = 8;            // MAV_AUTOPILOT_INVALID (a ground station)
}  // namespace mav

using Clock = std::chrono::steady_clock;

// ---- endpoints -----------------------------------------------------------------------------------
struct EndpointSpec {
  enum class Kind { kSerial, kUdpOut, kUdpIn };
  Kind kind = Kind::kSerial;
  std::string device;  // serial
  int baud = 57600;    // serial
  std::string host = "127.0.0.1";
  int port = 0;
};
// "HOST:PORT" (or ":PORT", "PORT" for 127.0.0.1); throws cli_io::CommandLineError.
EndpointSpec parse_udp(const std::string& text, EndpointSpec::Kind kind);
// The termios speed for a standard rate; throws cli_io::CommandLineError for another.
unsigned termios_speed(int baud);

class Endpoint {
 public:
  // Opens it; throws cli_io::BadInput with the reason ("/dev/ttyUSB0: no such serial port ...").
  explicit Endpoint(const EndpointSpec& spec);
  ~Endpoint();
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;

  int fd() const { return fd_; }
  const EndpointSpec& spec() const { return spec_; }
  std::string describe() const;
  // Appends what arrived (non-blocking) to `out`; the number of bytes. Throws cli_io::BadInput
  // when a serial port went away (the XBee unplugged).
  size_t read(std::vector<uint8_t>* out);
  // Sends `n` bytes as one unit (a datagram, or whole into the serial queue); false, counted in
  // dropped_bytes(), if it did not fit or there is no peer yet.
  bool write(const uint8_t* p, size_t n);
  // Writes what the serial queue holds as far as the port takes it (non-blocking).
  void flush();
  bool wants_write() const { return !queue_.empty(); }
  bool has_peer() const { return have_peer_; }
  uint64_t dropped_bytes() const { return dropped_; }
  static constexpr size_t kSerialQueueBytes = 4096;  // 0.7 s at 57600 baud

 private:
  EndpointSpec spec_;
  int fd_ = -1;
  bool have_peer_ = false;
  std::vector<uint8_t> peer_;  // sockaddr_in
  std::vector<uint8_t> queue_;
  uint64_t dropped_ = 0;
};

// ---- link statistics ------------------------------------------------------------------------------
struct DirectionStats {
  uint64_t bytes = 0;
  uint64_t frames = 0;     // good CRC
  uint64_t unchecked = 0;  // ids whose CRC_EXTRA this tool does not know
  uint64_t bad_crc = 0;
  uint64_t noise_bytes = 0;
  uint64_t lost = 0;           // frames missing by the senders' sequence numbers
  uint64_t duplicates = 0;     // a sequence number again, or one from the past
  uint64_t dropped_bytes = 0;  // what the far side could not take (set by the bridge)
  double loss_pct() const;     // lost / (frames + unchecked + lost)
};
std::string format_stats(const DirectionStats& s);

class LinkCounter {
 public:
  // Feeds received bytes; calls `on_frame` for each whole frame (good CRC, or an unknown id).
  void feed(const uint8_t* p, size_t n, const std::function<void(const telemetry::GroundFrame&)>& on_frame);
  DirectionStats stats() const;

 private:
  telemetry::GroundParser parser_;
  std::map<uint16_t, uint8_t> last_seq_;  // per (system, component)
  uint64_t bytes_ = 0, lost_ = 0, duplicates_ = 0;
};

// ---- the craft as the link shows it -------------------------------------------------------------------
struct CraftView {
  bool have_heartbeat = false, have_attitude = false, have_status = false, have_gps = false, have_position = false,
       have_mission = false;
  uint8_t system_id = 0, component_id = 0;
  telemetry::GcsHeartbeat heartbeat{};
  telemetry::Attitude attitude{};
  telemetry::SysStatus status{};
  telemetry::GpsRawInt gps{};
  telemetry::GlobalPositionInt position{};
  telemetry::MissionCurrent mission{};
  int reached = -1;                 // the last MISSION_ITEM_REACHED
  std::vector<std::string> events;  // STATUSTEXT and MISSION_ITEM_REACHED, the newest last
  static constexpr size_t kEvents = 5;
  // Takes in one frame; an event (a STATUSTEXT, an item reached) is also returned as a line.
  std::string on_frame(const telemetry::GroundFrame& f);
};
// "pilot", "failsafe", "script", "navigator" (HEARTBEAT.custom_mode: safety::Source).
std::string mode_name(uint32_t custom_mode);
std::string severity_name(uint8_t severity);
std::string render(const CraftView& v, const DirectionStats& from_craft, const DirectionStats* to_craft);

// ---- the bridge ------------------------------------------------------------------------------------------
struct BridgeOptions {
  EndpointSpec craft;
  std::vector<EndpointSpec> gcs;  // UDP peers, each sent every craft byte; their replies go to the craft
  double duration_s = 0;          // 0: until SIGINT/SIGTERM
  double stats_every_s = 0;       // 0: none; else a stats line on stderr
  bool watch = false;             // the watch view on stdout while bridging
};
struct BridgeResult {
  DirectionStats from_craft, to_craft;
};
BridgeResult bridge(const BridgeOptions& o, std::ostream& out, std::ostream& err);

// ---- a scripted ground station -------------------------------------------------------------------------
struct GcsOptions {
  uint8_t system_id = 255;     // QGroundControl's
  uint8_t component_id = 190;  // MAV_COMP_ID_MISSIONPLANNER
  uint8_t target_system = 0;   // 0: the first craft heard
  double timeout_s = 1.5;      // per request (the mission protocol's default)
  int retries = 5;
};

struct MissionItem {
  uint8_t frame = mav::kFrameGlobalRelativeAlt;
  uint16_t command = mav::kCmdNavWaypoint;
  uint8_t autocontinue = 1;
  float param[4] = {0, 0, 0, 0};
  int32_t lat_e7 = 0, lon_e7 = 0;
  float alt_m = 0;
};
// A .plan (QGroundControl's JSON) or a CSV of lat_deg,lon_deg,alt_m[,hold_s[,radius_m]] rows;
// throws cli_io::BadInput naming file and line.
std::vector<MissionItem> read_mission(const std::string& path);

class Gcs {
 public:
  Gcs(Endpoint& link, const GcsOptions& o, std::ostream& events);
  // Waits for the craft's HEARTBEAT (sending ours at 1 Hz); false after timeout_s.
  bool connect(double timeout_s);
  // Pumps the link for up to `seconds`, or until `done` says so; frames go to the view.
  void pump(double seconds, const std::function<bool(const telemetry::GroundFrame&)>& done = {});
  const CraftView& view() const { return view_; }
  const DirectionStats stats() const { return counter_.stats(); }
  uint8_t target_system() const { return target_system_; }
  uint8_t target_component() const { return target_component_; }

  // Throws cli_io::Error: exit 1 no answer within the retries, exit 3 the craft refused.
  std::vector<telemetry::ParamValueIn> list_params();
  telemetry::ParamValueIn get_param(const std::string& name);
  telemetry::ParamValueIn set_param(const std::string& name, float value);
  void upload_mission(const std::vector<MissionItem>& items);
  telemetry::CommandAck arm(bool arm, bool force);

  template <typename M>
  void send(const M& m) {
    uint8_t f[telemetry::kMaxFrameBytes];
    const uint8_t n = telemetry::encode(sender_, m, f);
    link_.write(f, n);
  }

 private:
  void heartbeat_if_due();
  bool take(const telemetry::GroundFrame& f, const std::function<bool(const telemetry::GroundFrame&)>& done);
  bool one_pass(Clock::time_point until, const std::function<bool(const telemetry::GroundFrame&)>& done);
  telemetry::ParamValueIn param_exchange(const std::string& name, int index, const float* set_value);
  Endpoint& link_;
  GcsOptions o_;
  std::ostream& events_;
  telemetry::Sender sender_;
  LinkCounter counter_;
  CraftView view_;
  uint8_t target_system_ = 0, target_component_ = 1;
  Clock::time_point next_heartbeat_{};
  std::deque<telemetry::GroundFrame> pending_;
};

std::string result_name(uint8_t mav_result);
std::string mission_result_name(uint8_t mav_mission_result);
std::string format_param(const telemetry::ParamValueIn& p);

}  // namespace quadlink
