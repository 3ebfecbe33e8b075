// SPDX-License-Identifier: BSD-3-Clause
// quad-link - the ground end of the telemetry link (docs/telemetry.md, "quad-link").
//
//   quad-link --serial /dev/ttyUSB0 --baud 57600       bridge the ground XBee to QGroundControl
//   quad-link --udp 127.0.0.1:14560                    the same for quad-sitl --udp 14560
//   quad-link watch --udp 127.0.0.1:14560              a terminal view of the craft
//   quad-link params --udp ... [--get NAME] [--set NAME=VALUE]
//   quad-link mission upload FILE --udp ...
//   quad-link arm|disarm [--force] --udp ...
//
// Exit 0 done; 1 the link failed (no such port, no answer within the retries, a bad mission
// file); 2 a bad command line; 3 the craft refused (a parameter, a mission, arming).
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>

#include "cli_io.h"
#include "link.h"

using namespace quadlink;

namespace {

const char kTool[] = "quad-link";

struct Where {
  std::string serial, udp;
  int baud = 57600;
  int listen = 0;
};

EndpointSpec craft_spec(const Where& w, bool listen_allowed) {
  const int given = (!w.serial.empty()) + (!w.udp.empty()) + (w.listen != 0);
  if (given == 0) {
    throw cli_io::CommandLineError(
        std::string("say where the craft is: --serial DEV (the ground XBee), --udp HOST:PORT "
                    "(quad-sitl --udp PORT)") +
        (listen_allowed ? " or --listen PORT (a bridge sending to us)" : ""));
  }
  if (given > 1) throw cli_io::CommandLineError("give only one of --serial, --udp, --listen");
  if (!w.serial.empty()) {
    EndpointSpec s;
    s.kind = EndpointSpec::Kind::kSerial;
    s.device = w.serial;
    s.baud = w.baud;
    termios_speed(w.baud);  // a bad rate is a command-line error, before the port is opened
    return s;
  }
  if (!w.udp.empty()) return parse_udp(w.udp, EndpointSpec::Kind::kUdpOut);
  if (!listen_allowed) throw cli_io::CommandLineError("--listen is for the ground-station commands, not the bridge");
  EndpointSpec s = parse_udp(std::to_string(w.listen), EndpointSpec::Kind::kUdpIn);
  s.host = "0.0.0.0";
  return s;
}

void print_stats(const char* what, const DirectionStats& s) { std::printf("%s %s\n", what, format_stats(s).c_str()); }

std::string format_seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", s);
  return b;
}

int run_watch(Gcs& g, const std::string& link_name, bool once, int count, double interval_s, double wait_s) {
  const bool tty = isatty(STDOUT_FILENO) != 0 && !once && count == 0;
  if (!g.connect(wait_s)) {
    throw cli_io::BadInput("no HEARTBEAT from the craft on " + link_name + " within " + format_seconds(wait_s) + " s");
  }
  if (once) {  // one full picture: the streams that come at all come within a couple of seconds
    g.pump(wait_s, [&](const telemetry::GroundFrame&) {
      const CraftView& v = g.view();
      return v.have_attitude && v.have_status;
    });
    count = 1;
  }
  for (int shown = 0; count == 0 || shown < count; ++shown) {
    if (shown > 0 || !once) g.pump(interval_s);
    if (tty) std::fputs("\x1b[H\x1b[2J", stdout);
    std::printf("%s%s", render(g.view(), g.stats(), nullptr).c_str(), tty ? "" : "\n");
    std::fflush(stdout);
  }
  if (once && !(g.view().have_attitude && g.view().have_status)) {
    throw cli_io::BadInput(std::string("no ") + (g.view().have_attitude ? "SYS_STATUS" : "ATTITUDE") +
                           " from the craft within " + format_seconds(wait_s) + " s");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "The ground end of the MAVLink telemetry link: a serial-to-UDP bridge for QGroundControl / MAVProxy, "
      "a terminal view, and a scripted ground station (parameters, missions, arming)"};
  app.set_version_flag("--version", QUAD_TOOL_VERSION);
  app.require_subcommand(0, 1);
  app.fallthrough();
  Where where;
  std::vector<std::string> gcs_peers;
  double duration_s = 0, stats_s = 10;
  bool watch_flag = false;
  GcsOptions go;
  int sysid = go.system_id, target = 0;
  double wait_s = 10;
  app.add_option("--serial", where.serial, "the craft's link: a serial port (the ground XBee, e.g. /dev/ttyUSB0)");
  app.add_option("--baud", where.baud, "serial rate (default 57600; the XBee Pro 900 ships at 9600)");
  app.add_option("--udp", where.udp, "the craft's link: a UDP port to send to first, HOST:PORT (quad-sitl --udp PORT)");
  app.add_option("--listen", where.listen,
                 "ground-station commands: listen on this UDP port and answer the sender (as QGroundControl does "
                 "on 14550), e.g. behind a quad-link bridge")
      ->check(CLI::Range(1, 65535));
  app.add_option("--gcs", gcs_peers,
                 "bridge: send the craft's stream to this UDP HOST:PORT and pass its replies on (repeatable; "
                 "default 127.0.0.1:14550, where QGroundControl listens)")
      ->allow_extra_args(false);
  app.add_option("--duration", duration_s, "bridge: stop after this many seconds (default: at Ctrl-C)")
      ->check(cli_io::above(0));
  app.add_option("--stats", stats_s, "bridge: a link-statistics line on stderr every this many seconds (0: none)")
      ->check(cli_io::at_least(0));
  app.add_flag("--watch", watch_flag, "bridge: show the watch view while bridging (alone: the same as `watch`)");
  app.add_option("--sysid", sysid, "our MAVLink system id (default 255, QGroundControl's)")->check(CLI::Range(1, 255));
  app.add_option("--target", target, "the craft's system id (default: the first craft heard)")
      ->check(CLI::Range(1, 255));
  app.add_option("--timeout", go.timeout_s, "seconds to wait for each answer before asking again (default 1.5)")
      ->check(cli_io::within(0.05, 60));
  app.add_option("--retries", go.retries, "times a request is asked again before giving up (default 5)")
      ->check(CLI::Range(0, 100));
  app.add_option("--wait", wait_s, "seconds to wait for the craft's first HEARTBEAT (default 10)")
      ->check(cli_io::within(0.1, 3600));

  CLI::App* watch = app.add_subcommand("watch", "live attitude, armed state and mode, battery, GPS, link statistics");
  bool once = false;
  int count = 0;
  double interval_s = 1;
  watch->add_flag("--once", once, "print one view once HEARTBEAT, ATTITUDE and SYS_STATUS came, then exit");
  watch->add_option("--count", count, "print this many views, --interval apart, then exit")
      ->check(CLI::Range(1, 1000000));
  watch->add_option("--interval", interval_s, "seconds between views (default 1)")->check(cli_io::within(0.05, 3600));

  CLI::App* params = app.add_subcommand("params", "list the parameters, or get / set some (PARAM_* protocol)");
  std::vector<std::string> gets, sets;
  params->add_option("--get", gets, "print this parameter (repeatable)")->allow_extra_args(false);
  params->add_option("--set", sets, "set NAME=VALUE and wait until the craft confirms it (repeatable)")
      ->allow_extra_args(false);

  CLI::App* mission = app.add_subcommand("mission", "the mission protocol");
  mission->require_subcommand(1);
  CLI::App* upload =
      mission->add_subcommand("upload", "upload FILE (a QGroundControl .plan, or CSV lat_deg,lon_deg,alt_m)");
  std::string mission_file;
  double follow_s = 0;
  upload->add_option("FILE", mission_file, "the mission: NAME.plan (QGroundControl) or a CSV")->required();
  upload
      ->add_option("--follow", follow_s,
                   "then report MISSION_ITEM_REACHED and STATUSTEXT for up to this many seconds, until the last "
                   "item is reached (exit 1 if it is not)")
      ->check(cli_io::above(0));

  bool force = false;
  CLI::App* arm = app.add_subcommand("arm", "arm (COMMAND_LONG MAV_CMD_COMPONENT_ARM_DISARM), report the COMMAND_ACK");
  arm->add_flag("--force", force, "skip the pre-arm checks (param2 21196); the kill switch still wins");
  CLI::App* disarm = app.add_subcommand("disarm", "disarm; in flight the craft refuses unless --force");
  disarm->add_flag("--force", force, "disarm even in flight (the motors stop: the craft falls)");

  int exit_code = 0;
  if (!cli_io::parse(app, argc, argv, kTool, &exit_code)) return exit_code;
  return cli_io::run(kTool, [&]() -> int {
    go.system_id = (uint8_t)sysid;
    go.target_system = (uint8_t)target;
    const bool client = watch->parsed() || params->parsed() || mission->parsed() || arm->parsed() || disarm->parsed();
    if (!gcs_peers.empty() && client) throw cli_io::CommandLineError("--gcs is for the bridge");
    // --watch alone is the `watch` command; with --gcs or --duration it bridges with the view.
    const bool bridging = !client && (!watch_flag || !gcs_peers.empty() || duration_s > 0);
    if (bridging) {
      BridgeOptions bo;
      bo.craft = craft_spec(where, false);
      if (gcs_peers.empty() && !watch_flag) gcs_peers.push_back("127.0.0.1:14550");
      for (const std::string& p : gcs_peers) bo.gcs.push_back(parse_udp(p, EndpointSpec::Kind::kUdpOut));
      bo.duration_s = duration_s;
      bo.stats_every_s = watch_flag ? 0 : stats_s;
      bo.watch = watch_flag;
      const BridgeResult r = bridge(bo, std::cout, std::cerr);
      print_stats("from the craft:", r.from_craft);
      print_stats("to the craft:  ", r.to_craft);
      return 0;
    }
    Endpoint link(craft_spec(where, true));
    Gcs g(link, go, std::cerr);
    if (watch_flag || watch->parsed()) return run_watch(g, link.describe(), once, count, interval_s, wait_s);
    if (!g.connect(wait_s)) {
      throw cli_io::BadInput("no HEARTBEAT from the craft on " + link.describe() + " within " + format_seconds(wait_s) +
                             " s");
    }
    if (params->parsed()) {
      for (const std::string& s : sets) {
        const size_t eq = s.find('=');
        char* end = nullptr;
        const std::string value = eq == std::string::npos ? "" : s.substr(eq + 1);
        const double v = std::strtod(value.c_str(), &end);
        if (eq == std::string::npos || eq == 0 || value.empty() || *end != '\0' || !std::isfinite(v)) {
          throw cli_io::CommandLineError("--set " + cli_io::excerpt(s) + ": expected NAME=VALUE (a number)");
        }
        if (eq > telemetry::kParamIdChars) throw cli_io::CommandLineError("--set: a name is at most 16 characters");
      }
      for (const std::string& s : sets) {
        const size_t eq = s.find('=');
        std::printf(
            "%s\n",
            format_param(g.set_param(s.substr(0, eq), (float)std::strtod(s.c_str() + eq + 1, nullptr))).c_str());
      }
      for (const std::string& n : gets) std::printf("%s\n", format_param(g.get_param(n)).c_str());
      if (sets.empty() && gets.empty()) {
        for (const auto& p : g.list_params()) std::printf("%s\n", format_param(p).c_str());
      }
      return 0;
    }
    if (upload->parsed()) {
      const std::vector<MissionItem> items = read_mission(mission_file);
      g.upload_mission(items);
      std::printf("mission of %zu items accepted\n", items.size());
      std::fflush(stdout);
      if (follow_s > 0) {
        const int last = (int)items.size() - 1;
        g.pump(follow_s, [&](const telemetry::GroundFrame&) { return g.view().reached == last; });
        if (g.view().reached != last) {
          throw cli_io::BadInput("the last item (" + std::to_string(last) + ") was not reached within " +
                                 std::to_string((int)follow_s) + " s");
        }
        std::printf("last item reached\n");
      }
      return 0;
    }
    const bool arming = arm->parsed();
    const telemetry::CommandAck ack = g.arm(arming, force);
    std::printf("%s: %s\n", arming ? "arm" : "disarm", result_name(ack.result).c_str());
    if (ack.result != (uint8_t)mav::Result::kAccepted) {
      throw cli_io::Error(cli_io::kRefused, std::string("the craft refused to ") + (arming ? "arm" : "disarm") + ": " +
                                                result_name(ack.result));
    }
    return 0;
  });
}
