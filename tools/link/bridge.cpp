// SPDX-License-Identifier: BSD-3-Clause
// bridge.cpp - the craft's link (the ground XBee, or quad-sitl's UDP port) to UDP ground stations.
#include <poll.h>
#include <unistd.h>

#include <csignal>
#include <string>

#include "link.h"

namespace quadlink {

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

BridgeResult bridge(const BridgeOptions& o, std::ostream& out, std::ostream& err) {
  Endpoint craft(o.craft);
  std::vector<std::unique_ptr<Endpoint>> gcs;
  for (const EndpointSpec& s : o.gcs) gcs.push_back(std::make_unique<Endpoint>(s));
  g_stop = 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);

  err << "quad-link: bridging " << craft.describe() << " <->";
  for (const auto& g : gcs) err << " " << g->describe();
  err << "\n";

  LinkCounter from_craft, to_craft;
  CraftView view;
  telemetry::Sender bridge_sender;
  bridge_sender.system_id = 255;
  bridge_sender.component_id = mav::kCompIdUdpBridge;
  const bool tty = isatty(STDOUT_FILENO) != 0;
  const Clock::time_point start = Clock::now();
  Clock::time_point last_craft_byte = start - std::chrono::hours(1);
  Clock::time_point next_prime = start, next_stats = start, next_view = start;
  std::vector<uint8_t> buf;
  const auto on_craft_frame = [&](const telemetry::GroundFrame& f) {
    if (o.watch) view.on_frame(f);
  };

  while (!g_stop && (o.duration_s <= 0 || seconds_since(start) < o.duration_s)) {
    // quad-sitl (like ArduPilot's SITL) answers whoever spoke last: until the craft is heard,
    // and whenever it falls silent, a HEARTBEAT from the bridge's own component tells it where.
    if (o.craft.kind != EndpointSpec::Kind::kSerial && Clock::now() >= next_prime &&
        seconds_since(last_craft_byte) > 2.0) {
      telemetry::Heartbeat hb{0, telemetry::kMavTypeGcs, mav::kAutopilotInvalid, 0,
                              (uint8_t)telemetry::MavState::kActive};
      uint8_t f[telemetry::kMaxFrameBytes];
      craft.write(f, telemetry::encode(bridge_sender, hb, f));
      next_prime = Clock::now() + std::chrono::seconds(1);
    }
    std::vector<pollfd> fds;
    fds.push_back({craft.fd(), (short)(POLLIN | (craft.wants_write() ? POLLOUT : 0)), 0});
    for (const auto& g : gcs) fds.push_back({g->fd(), POLLIN, 0});
    ::poll(fds.data(), fds.size(), 50);
    if (craft.wants_write()) craft.flush();

    buf.clear();
    if (craft.read(&buf) > 0) {
      last_craft_byte = Clock::now();
      from_craft.feed(buf.data(), buf.size(), on_craft_frame);
      for (const auto& g : gcs) g->write(buf.data(), buf.size());
    }
    for (const auto& g : gcs) {
      buf.clear();
      if (g->read(&buf) == 0) continue;
      to_craft.feed(buf.data(), buf.size(), nullptr);
      craft.write(buf.data(), buf.size());
    }

    const Clock::time_point now = Clock::now();
    if (o.stats_every_s > 0 && now >= next_stats && now > start) {
      next_stats = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.stats_every_s));
      if (seconds_since(start) > 0.5) {
        err << "quad-link: from the craft: " << format_stats(from_craft.stats()) << "\n"
            << "quad-link: to the craft:   " << format_stats(to_craft.stats()) << "\n";
      }
    }
    if (o.watch && now >= next_view) {
      next_view = now + std::chrono::seconds(1);
      DirectionStats up = to_craft.stats();
      up.dropped_bytes = craft.dropped_bytes();
      if (tty) out << "\x1b[H\x1b[2J";
      out << render(view, from_craft.stats(), &up) << (tty ? "" : "\n") << std::flush;
    }
  }
  BridgeResult r;
  r.from_craft = from_craft.stats();
  for (const auto& g : gcs) r.from_craft.dropped_bytes += g->dropped_bytes();
  r.to_craft = to_craft.stats();
  r.to_craft.dropped_bytes = craft.dropped_bytes();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  return r;
}

}  // namespace quadlink
