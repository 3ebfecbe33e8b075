// SPDX-License-Identifier: BSD-3-Clause
// telemetry_task.cpp - wires flight::status() and the loop's figures into libs/telemetry.
#include "telemetry_task.h"

#include "app.h"
#include "config.h"
#include "console.h"
#include "flight.h"
#include "hal/progmem.h"
#include "hal/uart.h"

namespace telemetry_task {

namespace {

uint8_t g_rx_storage[config::kTelemetryRxBytes];
uint8_t g_tx_storage[config::kTelemetryTxBytes];
hal::ByteRing g_rx(g_rx_storage, config::kTelemetryRxBytes);
hal::ByteRing g_tx(g_tx_storage, config::kTelemetryTxBytes);

telemetry::Sender g_sender;
telemetry::Parser g_parser;
telemetry::VersionPolicy g_version;
telemetry::StreamScheduler g_streams;
telemetry::TxStats g_tx_stats;
telemetry::Notices g_notices;
uint8_t g_notice_ticks;

constexpr uint8_t frame_bytes(uint8_t payload) {
  return (uint8_t)(telemetry::kHeaderBytesV2 + payload + telemetry::kChecksumBytes);
}
enum : uint8_t { kHeartbeat, kAttitude, kSysStatus };
constexpr telemetry::StreamSpec kStreams[] = {
    {frame_bytes(9), 1, true},     // HEARTBEAT
    {frame_bytes(28), 10, false},  // ATTITUDE
    {frame_bytes(43), 2, false},   // SYS_STATUS
};

constexpr bool ring_holds_every_stream(uint8_t i = 0) {
  return i == sizeof(kStreams) / sizeof(kStreams[0]) ||
         (kStreams[i].frame_bytes <= config::kTelemetryTxBytes && ring_holds_every_stream((uint8_t)(i + 1)));
}
static_assert(ring_holds_every_stream(), "a streamed frame would never fit the telemetry TX ring");

telemetry::CraftStatus craft_status() {
  const flight::Status s = flight::status();
  telemetry::CraftStatus c = {};
  c.armed = s.state != safety::State::kDisarmed;
  c.failsafe = s.state == safety::State::kFailsafeHold || s.state == safety::State::kFailsafeDescend;
  c.gyro_calibrated = s.gyro_calibrated;
  c.rc_link = s.rc_link;
  c.sensors_present = (uint8_t)(s.imu_healthy | s.sensors_lost | (s.gps_fix ? quad::kSensorGps : 0));
  c.sensors_healthy = (uint8_t)(s.imu_healthy | (s.gps_fix ? quad::kSensorGps : 0));
  const uint32_t load = app::loop_stats().average_cycles() * 1000UL / config::kLoopPeriodCycles;
  c.load_permille = load > 1000 ? (uint16_t)1000 : (uint16_t)load;
  c.battery_v = s.battery_v;
  c.battery_remaining_pct = -1;
  c.errors_comm = (uint16_t)(g_parser.stats().bad_crc + g_parser.stats().bad_length);
  return c;
}

uint8_t encode_stream(uint8_t stream, uint8_t* frame) {
  switch (stream) {
    case kHeartbeat: {
      const telemetry::CraftStatus c = craft_status();
      return telemetry::encode(
          g_sender, telemetry::quadrotor_heartbeat(c.armed, (uint32_t)flight::status().source, telemetry::mav_state(c)),
          frame);
    }
    case kAttitude: {
      const quad::AttitudeState a = flight::status().attitude;
      const telemetry::Attitude m = {app::now_ms(),     a.roll_rad,         a.pitch_rad,     a.yaw_rad,
                                     a.roll_rate_rad_s, a.pitch_rate_rad_s, a.yaw_rate_rad_s};
      return telemetry::encode(g_sender, m, frame);
    }
    default: return telemetry::encode(g_sender, telemetry::sys_status(craft_status()), frame);
  }
}

// The pending arming refusal or failsafe as a STATUSTEXT, if it fits whole now; true if sent.
bool send_notice() {
  if (!g_notices.refusal_pending() && !g_notices.failsafe_pending()) return false;
  telemetry::TextBuilder t;
  telemetry::Statustext m = {};
  const bool refusal = g_notices.refusal_pending();
  if (refusal) {
    m.severity = telemetry::Severity::kWarning;
    t.add(PSTR("PREARM:"), true);
    for (uint32_t bit = 1; bit; bit <<= 1) {
      if (!(g_notices.refusal_bits() & bit)) continue;
      t.add(PSTR(" "), true);
      t.add(safety::refusal_name(bit), true);
    }
  } else {
    m.severity = telemetry::Severity::kCritical;
    t.add(PSTR("FAILSAFE: "), true);
    t.add(safety::reason_name((safety::Reason)g_notices.failsafe_reason()), true);
  }
  m.text = t.text();
  uint8_t frame[telemetry::kMaxFrameBytes];
  telemetry::Sender trial = g_sender;  // the sequence advances only if the frame goes out
  const uint8_t n = telemetry::encode(trial, m, frame);
  if (n > hal::uart::tx_space(config::kTelemetryPort)) return false;  // stays pending
  g_sender = trial;
  ++g_tx_stats.frames;
  hal::uart::write(config::kTelemetryPort, frame, n);
  if (refusal) {
    g_notices.refusal_sent();
  } else {
    g_notices.failsafe_sent();
  }
  return true;
}

}  // namespace

void open_port() {
  hal::uart::open(config::kTelemetryPort, config::kTelemetryBaud, &g_rx, &g_tx);
  g_sender.system_id = config::kTelemetrySystemId;
}

void init() {
  // A warm restart keeps RAM: the link starts over as after power-up.
  g_parser.reset();
  g_version = telemetry::VersionPolicy();
  g_sender.sequence = 0;
  g_tx_stats = telemetry::TxStats();
  g_notices = telemetry::Notices();
  g_notice_ticks = 0;
  if (!g_streams.plan(config::kTelemetryBaud, kStreams, sizeof(kStreams) / sizeof(kStreams[0]), app::now_ms())) {
    console::text_P(PSTR("telemetry: link too slow for the heartbeat, streams off\r\n"));
  }
}

void run() {
  for (uint8_t i = 0; i < config::kTelemetryBytesPerLoop; ++i) {
    const int16_t c = hal::uart::read(config::kTelemetryPort);
    if (c < 0) break;
    if (g_parser.feed((uint8_t)c)) g_version.on_frame(g_parser.frame().version);
  }
  g_sender.version = g_version.version();
  // flight::status() costs ~80 us: refusals and failsafes are looked at kTelemetryNoticeHz.
  if (++g_notice_ticks >= config::kLoopHz / config::kTelemetryNoticeHz) {
    g_notice_ticks = 0;
    const flight::Status status = flight::status();
    g_notices.observe(status.last_refusal, (uint8_t)status.failsafe_reason);
  }
  if (send_notice()) return;  // one frame per iteration
  const uint8_t stream = g_streams.next(app::now_ms(), hal::uart::tx_space(config::kTelemetryPort));
  if (stream == telemetry::StreamScheduler::kNone) return;
  uint8_t frame[telemetry::kMaxFrameBytes];
  const uint8_t n = encode_stream(stream, frame);
  if (telemetry::admit_frame(g_tx_stats, n, hal::uart::tx_space(config::kTelemetryPort))) {
    hal::uart::write(config::kTelemetryPort, frame, n);
  }
}

Counters counters() {
  Counters c;
  c.tx = g_tx_stats;
  c.rx = g_parser.stats();
  c.deferred = g_streams.deferred();
  return c;
}

}  // namespace telemetry_task
