// SPDX-License-Identifier: BSD-3-Clause
// quad-link: the ground parser and the decoders, link statistics, mission files, the scripted
// ground station against a fake craft that loses and repeats messages, the bridge over a pty pair
// and UDP loopback, and the command line end to end.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <termios.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli_io.h"
#include "fake_craft.h"
#include "link.h"

using namespace quadlink;
using namespace telemetry;

namespace {

template <typename M>
std::vector<uint8_t> frame_of(Sender& s, const M& m) {
  uint8_t f[kMaxFrameBytes];
  const uint8_t n = encode(s, m, f);
  return std::vector<uint8_t>(f, f + n);
}

std::vector<GroundFrame> parse_all(const std::vector<uint8_t>& bytes, LinkCounter* counter) {
  std::vector<GroundFrame> out;
  counter->feed(bytes.data(), bytes.size(), [&](const GroundFrame& f) { out.push_back(f); });
  return out;
}

// ---- the parser and the decoders ----------------------------------------------------------------

TEST(LinkGroundParser, DecodesTheCraftsLongMessagesThatTheFirmwareParserCannotHold) {
  Sender s;
  SysStatus st{};
  st.sensors_present = 0x0220FC2F;
  st.voltage_battery_mv = 15920;
  st.load_permille = 619;
  st.battery_remaining_pct = -1;
  st.errors_comm = 3;
  Statustext t{Severity::kWarning, "PREARM: gyro-uncalibrated battery-low rc-lost xyz!", false, 0, 0};
  GpsRawInt g{};
  g.lat_e7 = 473977000;
  g.lon_e7 = 85456000;
  g.fix_type = 3;
  g.satellites_visible = 9;
  g.eph = 120;
  std::vector<uint8_t> bytes;
  for (const auto& f : {frame_of(s, st), frame_of(s, t), frame_of(s, g)}) bytes.insert(bytes.end(), f.begin(), f.end());
  LinkCounter c;
  const auto frames = parse_all(bytes, &c);
  ASSERT_EQ(frames.size(), 3U);
  SysStatus st2{};
  ASSERT_TRUE(decode(frames[0], st2));
  EXPECT_EQ(st2.sensors_present, 0x0220FC2FU);
  EXPECT_EQ(st2.voltage_battery_mv, 15920);
  EXPECT_EQ(st2.load_permille, 619);
  EXPECT_EQ(st2.battery_remaining_pct, -1);
  EXPECT_EQ(st2.errors_comm, 3);
  StatustextIn t2{};
  ASSERT_TRUE(decode(frames[1], t2));
  EXPECT_EQ(t2.severity, (uint8_t)Severity::kWarning);
  EXPECT_STREQ(t2.text, "PREARM: gyro-uncalibrated battery-low rc-lost xyz!");
  GpsRawInt g2{};
  ASSERT_TRUE(decode(frames[2], g2));
  EXPECT_EQ(g2.lat_e7, 473977000);
  EXPECT_EQ(g2.satellites_visible, 9);
  EXPECT_FALSE(decode(frames[2], st2));  // another message
  EXPECT_EQ(c.stats().frames, 3U);
  EXPECT_EQ(c.stats().bad_crc, 0U);
}

TEST(LinkGroundParser, CountsBadCrcNoiseAndUncheckedIdsAndStaysInStep) {
  Sender s;
  std::vector<uint8_t> bytes = {0x00, 0x55, 0x13};  // line noise
  auto hb = frame_of(s, quadrotor_heartbeat(true, 1, MavState::kActive));
  auto bad = frame_of(s, quadrotor_heartbeat(false, 1, MavState::kStandby));
  bad[12] ^= 0x20;  // a payload bit flipped
  // An id this tool has no CRC_EXTRA for (a MAVLink 2 frame of message 0x123456, 3 bytes).
  std::vector<uint8_t> unknown = {kStxV2, 3, 0, 0, 9, 7, 1, 0x56, 0x34, 0x12, 1, 2, 3, 0xAB, 0xCD};
  auto att = frame_of(s, Attitude{1234, 0.5F, -0.25F, 1.0F, 0, 0, 0});
  for (const auto* f : {&hb, &bad, &unknown, &att}) bytes.insert(bytes.end(), f->begin(), f->end());
  LinkCounter c;
  const auto frames = parse_all(bytes, &c);
  ASSERT_EQ(frames.size(), 3U);  // heartbeat, the unknown one (unchecked), attitude
  EXPECT_TRUE(frames[0].checked);
  EXPECT_FALSE(frames[1].checked);
  EXPECT_EQ(frames[1].message_id, 0x123456U);
  Attitude a{};
  EXPECT_FALSE(decode(frames[1], a));
  ASSERT_TRUE(decode(frames[2], a));
  EXPECT_FLOAT_EQ(a.pitch_rad, -0.25F);
  const DirectionStats st = c.stats();
  EXPECT_EQ(st.bad_crc, 1U);
  EXPECT_EQ(st.unchecked, 1U);
  EXPECT_EQ(st.frames, 2U);
  EXPECT_GE(st.noise_bytes, 3U);
  // The bad frame's sequence number never arrived whole: counted lost.
  EXPECT_EQ(st.lost, 1U);
}

TEST(LinkGroundParser, MavlinkOneAndTheDeprecatedMissionRequest) {
  Sender s;
  s.version = Version::kV1;
  auto hb = frame_of(s, quadrotor_heartbeat(true, 4, MavState::kActive));
  // MISSION_REQUEST (40) as an older craft sends it, built by hand: seq 7, MAVLink 2.
  std::vector<uint8_t> req = {kStxV2, 4, 0, 0, 0, 1, 1, 40, 0, 0, 7, 0, 255, 190};
  MessageInfo info{};
  ASSERT_TRUE(ground_message_info(40, &info));
  uint16_t crc = kCrcSeed;
  for (size_t i = 1; i < req.size(); ++i) crc = crc_accumulate(req[i], crc);
  crc = crc_accumulate(info.crc_extra, crc);
  req.push_back((uint8_t)crc);
  req.push_back((uint8_t)(crc >> 8));
  std::vector<uint8_t> bytes = hb;
  bytes.insert(bytes.end(), req.begin(), req.end());
  LinkCounter c;
  const auto frames = parse_all(bytes, &c);
  ASSERT_EQ(frames.size(), 2U);
  GcsHeartbeat h{};
  ASSERT_TRUE(decode(frames[0], h));
  EXPECT_EQ(frames[0].version, Version::kV1);
  EXPECT_EQ(h.custom_mode, 4U);
  EXPECT_EQ(mode_name(h.custom_mode), "navigator");
  MissionRequestInt r{};
  ASSERT_TRUE(decode(frames[1], r));
  EXPECT_EQ(r.seq, 7);
  EXPECT_EQ(r.target_component, 190);
}

TEST(LinkCounter, SequenceGapsAreLossDuplicatesAreNot) {
  Sender s;
  LinkCounter c;
  std::vector<uint8_t> bytes;
  const Attitude a{};
  for (int i = 0; i < 300; ++i) {  // wraps the sequence number
    auto f = frame_of(s, a);
    if (i % 10 == 3) continue;  // every tenth lost: 30
    bytes.insert(bytes.end(), f.begin(), f.end());
    if (i == 100) bytes.insert(bytes.end(), f.begin(), f.end());  // one duplicate
  }
  parse_all(bytes, &c);
  const DirectionStats st = c.stats();
  EXPECT_EQ(st.frames, 271U);
  EXPECT_EQ(st.lost, 30U);
  EXPECT_EQ(st.duplicates, 1U);
  EXPECT_NEAR(st.loss_pct(), 100.0 * 30 / 301, 1e-9);
}

TEST(LinkCraftView, RendersStateAndCollectsEvents) {
  Sender s;
  LinkCounter c;
  CraftView v;
  std::vector<uint8_t> bytes;
  for (const auto& f : {frame_of(s, quadrotor_heartbeat(true, 2, MavState::kCritical)),
                        frame_of(s, Attitude{1000, 0.1745329F, 0, 0, 0, 0, 0}),
                        frame_of(s, Statustext{Severity::kCritical, "FAILSAFE: rc-lost", false, 0, 0}),
                        frame_of(s, MissionItemReached{2})}) {
    bytes.insert(bytes.end(), f.begin(), f.end());
  }
  std::vector<std::string> events;
  c.feed(bytes.data(), bytes.size(), [&](const GroundFrame& f) {
    const std::string e = v.on_frame(f);
    if (!e.empty()) events.push_back(e);
  });
  ASSERT_EQ(events.size(), 2U);
  EXPECT_EQ(events[0], "CRITICAL: FAILSAFE: rc-lost");
  EXPECT_EQ(events[1], "MISSION_ITEM_REACHED 2");
  const std::string out = render(v, c.stats(), nullptr);
  EXPECT_NE(out.find("ARMED, mode failsafe, CRITICAL"), std::string::npos) << out;
  EXPECT_NE(out.find("roll  +10.00 deg"), std::string::npos) << out;
  EXPECT_NE(out.find("battery   no SYS_STATUS yet"), std::string::npos) << out;
  EXPECT_NE(out.find("gps       not on the link"), std::string::npos) << out;
  EXPECT_NE(out.find("4 frames, 0 bad CRC, 0 lost"), std::string::npos) << out;
}

// ---- mission files ------------------------------------------------------------------------------

std::string temp_file(const std::string& name, const std::string& content) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << content;
  return path;
}

int exit_code_of(const std::function<void()>& f, std::string* message) {
  try {
    f();
  } catch (const cli_io::Error& e) {
    *message = e.what();
    return e.code;
  }
  return 0;
}

TEST(LinkMissionFile, CsvRowsBecomeWaypointsAboveHome) {
  const auto items = read_mission(temp_file("m.csv",
                                            "lat_deg,lon_deg,alt_m,hold_s\n"
                                            "# three points\n"
                                            "47.3977419, 8.5455939, 10\n"
                                            "47.3978, 8.5457, 12.5, 2\n"
                                            "-33.8688,151.2093,5,0,1.5\n"));
  ASSERT_EQ(items.size(), 3U);
  EXPECT_EQ(items[0].lat_e7, 473977419);
  EXPECT_EQ(items[0].lon_e7, 85455939);
  EXPECT_EQ(items[0].command, mav::kCmdNavWaypoint);
  EXPECT_EQ(items[0].frame, mav::kFrameGlobalRelativeAlt);
  EXPECT_FLOAT_EQ(items[1].alt_m, 12.5F);
  EXPECT_FLOAT_EQ(items[1].param[0], 2.0F);
  EXPECT_EQ(items[2].lat_e7, -338688000);
  EXPECT_FLOAT_EQ(items[2].param[1], 1.5F);
}

TEST(LinkMissionFile, QGroundControlPlan) {
  const auto items = read_mission(temp_file("m.plan", R"({"fileType": "Plan", "version": 1,
    "mission": {"items": [
      {"type": "SimpleItem", "command": 22, "frame": 3, "autoContinue": true, "doJumpId": 1,
       "params": [0, 0, 0, null, 47.3977, 8.5456, 5]},
      {"type": "SimpleItem", "command": 16, "frame": 3, "autoContinue": true, "doJumpId": 2,
       "params": [1, 0, 0, null, 47.3979, 8.5458, 8]}],
     "plannedHomePosition": [47.3977, 8.5456, 488]}})"));
  ASSERT_EQ(items.size(), 2U);
  EXPECT_EQ(items[0].command, 22);
  EXPECT_TRUE(std::isnan(items[0].param[3]));
  EXPECT_EQ(items[1].lat_e7, 473979000);
  EXPECT_FLOAT_EQ(items[1].alt_m, 8.0F);
  EXPECT_FLOAT_EQ(items[1].param[0], 1.0F);
}

TEST(LinkMissionFile, BadFilesSayWhereAndWhy) {
  std::string m;
  EXPECT_EQ(exit_code_of([] { read_mission(temp_file("b1.csv", "47.1,8.2,10\n91,8,10\n")); }, &m), 1);
  EXPECT_NE(m.find("b1.csv:2: latitude"), std::string::npos) << m;
  EXPECT_EQ(exit_code_of([] { read_mission(temp_file("b2.csv", "47.1,8.2\n")); }, &m), 1);
  EXPECT_NE(m.find("b2.csv:1: expected lat_deg,lon_deg,alt_m"), std::string::npos) << m;
  EXPECT_EQ(exit_code_of([] { read_mission(temp_file("b3.csv", "# nothing\n")); }, &m), 1);
  EXPECT_NE(m.find("no waypoints"), std::string::npos) << m;
  EXPECT_EQ(exit_code_of(
                [] {
                  read_mission(temp_file("b4.plan",
                                         "{\"mission\": {\"items\": [{\"type\": "
                                         "\"ComplexItem\"}]}}"));
                },
                &m),
            1);
  EXPECT_NE(m.find("only simple items"), std::string::npos) << m;
  EXPECT_EQ(exit_code_of([] { read_mission(temp_file("b5.plan", "{not json")); }, &m), 1);
  EXPECT_NE(m.find("not a QGroundControl .plan"), std::string::npos) << m;
  EXPECT_EQ(exit_code_of([] { read_mission("/nonexistent/m.csv"); }, &m), 1);
}

// ---- the ground station against the fake craft --------------------------------------------------------

struct Session {
  fake::Craft craft;
  std::unique_ptr<Endpoint> link;
  std::unique_ptr<Gcs> gcs;
  std::ostringstream events;
  void open() {
    craft.start();
    EndpointSpec spec = parse_udp("127.0.0.1:" + std::to_string(craft.port()), EndpointSpec::Kind::kUdpOut);
    link = std::make_unique<Endpoint>(spec);
    GcsOptions o;
    o.timeout_s = 0.25;
    o.retries = 4;
    gcs = std::make_unique<Gcs>(*link, o, events);
    ASSERT_TRUE(gcs->connect(3));
    EXPECT_EQ(gcs->target_system(), 1);
  }
};

TEST(LinkGcs, ListsEveryParameterEvenWhenTheStreamLosesSomeAndRepeatsOthers) {
  Session s;
  // PARAM_VALUE: the 2nd and 4th of the list lost, the 3rd sent twice.
  s.craft.out_fate = [](uint32_t id, int n) {
    return id == msg::kParamValue ? (n == 1 || n == 3 ? 1 : n == 2 ? 2 : 0) : 0;
  };
  s.open();
  const auto list = s.gcs->list_params();
  ASSERT_EQ(list.size(), 5U);
  EXPECT_STREQ(list[0].param_id, "RATE_ROLL_KP");
  EXPECT_STREQ(list[1].param_id, "RATE_ROLL_KI");
  EXPECT_STREQ(list[3].param_id, "BATT_LOW_V");
  EXPECT_FLOAT_EQ(list[3].param_value, 14.0F);
  EXPECT_NE(s.events.str().find("parameter #1 of 5 missing"), std::string::npos) << s.events.str();
}

TEST(LinkGcs, ListRetriesARequestListThatWasLost) {
  Session s;
  s.craft.in_lost = [](uint32_t id, int n) { return id == msg::kParamRequestList && n < 2; };
  s.open();
  EXPECT_EQ(s.gcs->list_params().size(), 5U);
}

TEST(LinkGcs, SetIsConfirmedByTheValueComingBackAndSurvivesALostSet) {
  Session s;
  s.craft.in_lost = [](uint32_t id, int n) { return id == msg::kParamSet && n == 0; };
  s.open();
  const ParamValueIn v = s.gcs->set_param("RATE_ROLL_KP", 0.095F);
  EXPECT_FLOAT_EQ(v.param_value, 0.095F);
  std::lock_guard<std::mutex> lock(s.craft.mu);
  EXPECT_FLOAT_EQ(s.craft.params[0].second, 0.095F);
  EXPECT_EQ(s.craft.param_sets.load(), 1);  // the first was lost on the way: only the re-sent one came
}

TEST(LinkGcs, ARefusedSetIsExitThreeAndTheCraftsReasonIsReported) {
  Session s;
  s.open();
  std::string m;
  EXPECT_EQ(exit_code_of([&] { s.gcs->set_param("BATT_LOW_V", 99.0F); }, &m), cli_io::kRefused);
  EXPECT_NE(m.find("the craft refused BATT_LOW_V = 99: it stays 14"), std::string::npos) << m;
  EXPECT_NE(s.events.str().find("WARNING: PARAM: BATT_LOW_V out of range 10..20"), std::string::npos) << s.events.str();
}

TEST(LinkGcs, AnUnknownParameterIsNoAnswerAfterTheRetries) {
  Session s;
  s.open();
  std::string m;
  EXPECT_EQ(exit_code_of([&] { s.gcs->get_param("NO_SUCH_PARAM"); }, &m), cli_io::kBadInput);
  EXPECT_NE(m.find("no PARAM_VALUE for NO_SUCH_PARAM after 5 tries"), std::string::npos) << m;
  EXPECT_EQ(exit_code_of([&] { s.gcs->get_param("SEVENTEEN_CHARS_X"); }, &m), cli_io::kCommandLine);
}

TEST(LinkGcs, MissionUploadSurvivesLostItemsLostRequestsAndDuplicates) {
  Session s;
  // The craft loses the first MISSION_COUNT and the 2nd item; its 2nd MISSION_REQUEST_INT is lost
  // and its 3rd sent twice.
  s.craft.in_lost = [](uint32_t id, int n) {
    return (id == msg::kMissionCount && n == 0) || (id == msg::kMissionItemInt && n == 1);
  };
  s.craft.out_fate = [](uint32_t id, int n) {
    return id == msg::kMissionRequestInt ? (n == 1 ? 1 : n == 2 ? 2 : 0) : 0;
  };
  s.open();
  std::vector<MissionItem> items(3);
  for (int i = 0; i < 3; ++i) {
    items[(size_t)i].lat_e7 = 473977000 + i * 1000;
    items[(size_t)i].lon_e7 = 85456000;
    items[(size_t)i].alt_m = 10.0F + (float)i;
  }
  s.gcs->upload_mission(items);
  s.gcs->pump(0.5, [&](const GroundFrame&) { return s.gcs->view().reached == 2; });
  std::lock_guard<std::mutex> lock(s.craft.mu);
  ASSERT_EQ(s.craft.mission.size(), 3U);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s.craft.mission[(size_t)i].seq, i);
    EXPECT_EQ(s.craft.mission[(size_t)i].x, 473977000 + i * 1000);
    EXPECT_FLOAT_EQ(s.craft.mission[(size_t)i].z, 10.0F + (float)i);
    EXPECT_EQ(s.craft.mission[(size_t)i].command, mav::kCmdNavWaypoint);
    EXPECT_EQ(s.craft.mission[(size_t)i].current, i == 0 ? 1 : 0);
  }
  EXPECT_EQ(s.gcs->view().reached, 2);
  const std::string ev = s.events.str();
  EXPECT_NE(ev.find("MISSION_ITEM_REACHED 0"), std::string::npos) << ev;
  EXPECT_NE(ev.find("MISSION_ITEM_REACHED 2"), std::string::npos) << ev;
}

TEST(LinkGcs, MissionUploadGivesUpAndCancelsWhenTheCraftNeverAsks) {
  Session s;
  s.craft.in_lost = [](uint32_t id, int) { return id == msg::kMissionCount; };
  s.open();
  std::string m;
  std::vector<MissionItem> items(2);
  EXPECT_EQ(exit_code_of([&] { s.gcs->upload_mission(items); }, &m), cli_io::kBadInput);
  EXPECT_NE(m.find("no answer from the craft after 5 tries (MISSION_COUNT); cancelled"), std::string::npos) << m;
}

TEST(LinkGcs, ArmReportsTheAckAndRetriesWithTheConfirmationCountingUp) {
  Session s;
  s.craft.in_lost = [](uint32_t id, int n) { return id == msg::kCommandLong && n == 0; };
  s.open();
  const CommandAck a = s.gcs->arm(true, false);
  EXPECT_EQ(a.result, (uint8_t)mav::Result::kAccepted);
  EXPECT_EQ(a.command, mav::kCmdComponentArmDisarm);
  s.gcs->pump(0.5, [&](const GroundFrame&) { return (s.gcs->view().heartbeat.base_mode & kModeFlagSafetyArmed) != 0; });
  EXPECT_NE(s.gcs->view().heartbeat.base_mode & kModeFlagSafetyArmed, 0);
  std::lock_guard<std::mutex> lock(s.craft.mu);
  ASSERT_EQ(s.craft.confirmations.size(), 1U);  // the first was lost before the craft saw it
  EXPECT_EQ(s.craft.confirmations[0], 1);
}

TEST(LinkGcs, ARefusedArmIsDeniedWithThePrearmReasonAndForceOverrides) {
  Session s;
  s.craft.refuse_arm = true;
  s.open();
  EXPECT_EQ(s.gcs->arm(true, false).result, (uint8_t)mav::Result::kDenied);
  s.gcs->pump(0.3);
  EXPECT_NE(s.events.str().find("WARNING: PREARM: gyro-uncalibrated"), std::string::npos) << s.events.str();
  EXPECT_EQ(s.gcs->arm(true, true).result, (uint8_t)mav::Result::kAccepted);
  EXPECT_EQ(s.gcs->arm(false, false).result, (uint8_t)mav::Result::kAccepted);
}

// ---- the bridge over a pty pair and UDP loopback ----------------------------------------------------------

int udp_socket(int* port) {
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  *port = ntohs(a.sin_port);
  return s;
}

// Reads from fd until `want` bytes came or 3 s passed.
std::vector<uint8_t> read_for(int fd, size_t want, sockaddr_in* from = nullptr, bool socket = true) {
  std::vector<uint8_t> got;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (got.size() < want && std::chrono::steady_clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    uint8_t b[4096];
    sockaddr_in f{};
    socklen_t len = sizeof f;
    const ssize_t n =
        socket ? ::recvfrom(fd, b, sizeof b, 0, reinterpret_cast<sockaddr*>(&f), &len) : ::read(fd, b, sizeof b);
    if (n <= 0) continue;
    if (from) *from = f;
    got.insert(got.end(), b, b + n);
  }
  return got;
}

TEST(LinkBridge, PassesBytesBothWaysUnchangedAndCountsWhatItSaw) {
  int master = -1, slave = -1;
  char name[128];
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  termios t{};
  ::tcgetattr(master, &t);
  ::cfmakeraw(&t);
  ::tcsetattr(master, TCSANOW, &t);
  int gcs_port = 0;
  const int gcs = udp_socket(&gcs_port);

  BridgeOptions o;
  o.craft.kind = EndpointSpec::Kind::kSerial;
  o.craft.device = name;
  o.craft.baud = 57600;
  o.gcs.push_back(parse_udp("127.0.0.1:" + std::to_string(gcs_port), EndpointSpec::Kind::kUdpOut));
  o.duration_s = 2.0;
  std::ostringstream out, err;
  BridgeResult r;
  std::thread b([&] { r = bridge(o, out, err); });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  // The craft's side: 20 frames (one lost on purpose, one with a bad CRC) and some noise.
  Sender craft;
  std::vector<uint8_t> down = {0x11, 0x22};
  for (int i = 0; i < 20; ++i) {
    auto f = frame_of(craft, Attitude{(uint32_t)i, 0.5F, 0.5F, 0.5F, 0.5F, 0.5F, 0.5F});  // not truncated
    if (i == 5) continue;
    if (i == 9) f[15] ^= 1;
    down.insert(down.end(), f.begin(), f.end());
  }
  ASSERT_EQ(::write(master, down.data(), down.size()), (ssize_t)down.size());
  sockaddr_in bridge_addr{};
  const std::vector<uint8_t> at_gcs = read_for(gcs, down.size(), &bridge_addr);
  EXPECT_EQ(at_gcs, down);

  // The ground station's side: a PARAM_SET and a COMMAND_LONG back through the serial port.
  Sender ground;
  ground.system_id = 255;
  ground.component_id = 190;
  std::vector<uint8_t> up = frame_of(ground, ParamSet{1, 1, "RATE_ROLL_KP", 0.1F, kParamTypeReal32});
  CommandLong c{};
  c.command = mav::kCmdComponentArmDisarm;
  const auto cf = frame_of(ground, c);
  up.insert(up.end(), cf.begin(), cf.end());
  ASSERT_EQ(::sendto(gcs, up.data(), up.size(), 0, reinterpret_cast<sockaddr*>(&bridge_addr), sizeof bridge_addr),
            (ssize_t)up.size());
  EXPECT_EQ(read_for(master, up.size(), nullptr, false), up);
  b.join();
  EXPECT_EQ(r.from_craft.bytes, down.size());
  EXPECT_EQ(r.from_craft.frames, 18U);
  EXPECT_EQ(r.from_craft.bad_crc, 1U);
  EXPECT_EQ(r.from_craft.lost, 2U);  // the one never sent, the one with the bad CRC
  EXPECT_EQ(r.from_craft.noise_bytes, 2U);
  EXPECT_EQ(r.to_craft.frames, 2U);
  EXPECT_EQ(r.to_craft.bad_crc, 0U);
  EXPECT_EQ(r.to_craft.bytes, up.size());
  ::close(gcs);
  ::close(master);
  ::close(slave);
}

TEST(LinkBridge, AttachesToAUdpCraftAndTellsItWhereToSend) {
  fake::Craft craft;  // stands in for quad-sitl --udp: silent until it hears from us
  craft.start();
  int gcs_port = 0;
  const int gcs = udp_socket(&gcs_port);
  BridgeOptions o;
  o.craft = parse_udp("127.0.0.1:" + std::to_string(craft.port()), EndpointSpec::Kind::kUdpOut);
  o.gcs.push_back(parse_udp("127.0.0.1:" + std::to_string(gcs_port), EndpointSpec::Kind::kUdpOut));
  o.duration_s = 1.5;
  std::ostringstream out, err;
  BridgeResult r;
  std::thread b([&] { r = bridge(o, out, err); });
  const std::vector<uint8_t> got = read_for(gcs, 200);
  b.join();
  LinkCounter c;
  CraftView v;
  c.feed(got.data(), got.size(), [&](const GroundFrame& f) { v.on_frame(f); });
  EXPECT_TRUE(v.have_heartbeat);
  EXPECT_TRUE(v.have_attitude);
  EXPECT_EQ(c.stats().bad_crc, 0U);
  EXPECT_GT(r.from_craft.frames, 2U);
  ::close(gcs);
}

// ---- the command line ----------------------------------------------------------------------------------

struct ToolRun {
  int code;
  std::string out, err;
};
ToolRun run(const std::string& args) {
  const std::string err_path = ::testing::TempDir() + "quad_link_err." + std::to_string(::getpid()) + ".txt";
  const std::string cmd = std::string(QUAD_LINK_BIN) + " " + args + " 2>" + err_path;
  FILE* p = ::popen(cmd.c_str(), "r");
  ToolRun r{};
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_path);
  r.err.assign(std::istreambuf_iterator<char>(e), std::istreambuf_iterator<char>());
  return r;
}

TEST(LinkCli, BadCommandLinesAreExitTwoWithOneLine) {
  for (const char* args : {"--bogus", "--serial /dev/ttyUSB0 --baud 12345", "", "--serial /dev/x --udp 127.0.0.1:5",
                           "--udp nohost:12", "--udp 127.0.0.1:99999", "params --set X", "params --set X=abc",
                           "watch --count 0", "mission upload", "--timeout -1", "--listen 14550"}) {
    const ToolRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("quad-link: ", 0), 0U) << args << ": " << r.err;
  }
}

TEST(LinkCli, AMissingPortOrASilentCraftIsExitOneWithTheReason) {
  ToolRun r = run("--serial /dev/ttyUSB_quad_link_test");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/dev/ttyUSB_quad_link_test: no such serial port"), std::string::npos) << r.err;
  r = run("watch --once --serial /dev/null");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("not a serial port"), std::string::npos) << r.err;
  int port = 0;
  const int silent = udp_socket(&port);  // a port nobody answers on
  r = run("watch --once --wait 0.5 --udp 127.0.0.1:" + std::to_string(port));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no HEARTBEAT from the craft on udp 127.0.0.1:" + std::to_string(port) + " within 0.5 s"),
            std::string::npos)
      << r.err;
  ::close(silent);
}

TEST(LinkCli, TheToolAgainstTheFakeCraft) {
  fake::Craft craft;
  craft.refuse_arm = true;
  craft.start();
  const std::string at = " --timeout 0.3 --udp 127.0.0.1:" + std::to_string(craft.port());
  ToolRun r = run("params" + at);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("RATE_ROLL_KP     0.0799999982"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5) << r.out;
  r = run("params --set FS_TIMEOUT_S=1.5 --get RATE_PITCH_KP" + at);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "FS_TIMEOUT_S     1.5\nRATE_PITCH_KP    0.0799999982\n");
  r = run("params --set BATT_LOW_V=5" + at);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("PARAM: BATT_LOW_V out of range"), std::string::npos) << r.err;
  r = run("arm" + at);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.out.find("arm: MAV_RESULT_DENIED"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("quad-link: the craft refused to arm: MAV_RESULT_DENIED"), std::string::npos) << r.err;
  r = run("arm --force" + at);
  EXPECT_EQ(r.code, 0) << r.err;
  const std::string csv = temp_file("cli.csv", "47.3977,8.5456,5\n47.3978,8.5457,6\n47.3979,8.5458,7\n");
  r = run("mission upload " + csv + " --follow 3" + at);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "mission of 3 items accepted\nlast item reached\n");
  EXPECT_NE(r.err.find("craft: MISSION_ITEM_REACHED 2"), std::string::npos) << r.err;
  r = run("watch --once --wait 1" + at);  // this craft sends no SYS_STATUS: the picture, then exit 1
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("battery   no SYS_STATUS yet"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("quad-link: no SYS_STATUS from the craft within 1 s"), std::string::npos) << r.err;
  r = run("watch --count 2 --interval 0.3" + at);
  EXPECT_EQ(r.code, 0) << r.err;
  size_t views = 0;
  for (size_t at_pos = r.out.find("craft     system 1"); at_pos != std::string::npos;
       at_pos = r.out.find("craft     system 1", at_pos + 1)) {
    ++views;
  }
  EXPECT_EQ(views, 2U) << r.out;
  EXPECT_NE(r.out.find("ARMED, mode pilot"), std::string::npos) << r.out;
  std::lock_guard<std::mutex> lock(craft.mu);
  EXPECT_TRUE(craft.armed);
  EXPECT_EQ(craft.mission.size(), 3U);
}

}  // namespace
