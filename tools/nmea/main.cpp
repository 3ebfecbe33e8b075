// SPDX-License-Identifier: BSD-3-Clause
// quad-nmea: runs an NMEA 0183 byte stream through the firmware's parser (libs/gps) and prints
// what it understood, one JSON object per line, so a user can check a receiver (or a log) with
// exactly the code that will fly.
//
//   quad-nmea capture.log            one object per GGA/RMC/GLL/GNS, then the counters
//   quad-nmea --all < /dev/ttyUSB0   VTG and GSA too, from stdin
//   quad-nmea --track track.png log  also plot the fixes in metres about the first one
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_io.h"
#include "gps.h"
#include "plot.h"

namespace {

const char* talker_name(gps::Talker t) {
  switch (t) {
    case gps::Talker::kGP: return "GP";
    case gps::Talker::kGN: return "GN";
    case gps::Talker::kGL: return "GL";
    case gps::Talker::kGA: return "GA";
    case gps::Talker::kGB: return "GB";
    case gps::Talker::kBD: return "BD";
    case gps::Talker::kGQ: return "GQ";
    default: return "??";
  }
}

const char* sentence_name(gps::Sentence s) {
  switch (s) {
    case gps::Sentence::kGga: return "GGA";
    case gps::Sentence::kRmc: return "RMC";
    case gps::Sentence::kVtg: return "VTG";
    case gps::Sentence::kGsa: return "GSA";
    case gps::Sentence::kGll: return "GLL";
    case gps::Sentence::kGns: return "GNS";
    default: return "?";
  }
}

double round_mm(double x) { return std::round(x * 1000.0) / 1000.0; }

// The parser's state after a sentence: every value it has committed so far (null if none yet),
// as gpsd reports its merged fix.
nlohmann::ordered_json describe(const gps::NmeaParser& p) {
  nlohmann::ordered_json j;
  j["talker"] = talker_name(p.last_talker());
  j["type"] = sentence_name(p.last_sentence());
  j["fix"] = p.has_fix();
  auto put = [&](const char* key, gps::Item item, auto value) {
    if (p.valid(item)) {
      j[key] = value;
    } else {
      j[key] = nullptr;
    }
  };
  put("quality", gps::kFixQuality, (int)p.fix_quality());
  // Divisions (not * 1e-7): correctly rounded, so 415749702 prints as 41.5749702.
  put("lat", gps::kLocation, p.location().lat_e7 / 1e7);
  put("lon", gps::kLocation, p.location().lon_e7 / 1e7);
  put("alt_m", gps::kAltitude, p.altitude_mm() / 1e3);
  put("speed_m_s", gps::kSpeed, round_mm(p.speed_knots_e3() * (1852.0 / 3600.0 / 1000.0)));
  put("course_deg", gps::kCourse, p.course_cdeg() / 100.0);
  put("sats", gps::kSatellites, (int)p.satellites());
  put("hdop", gps::kHdop, p.hdop_e2() / 100.0);
  put("mode", gps::kFixMode, (int)p.fix_mode());
  put("variation_deg", gps::kVariation, p.variation_cdeg() / 100.0);
  if (p.last_sentence() == gps::Sentence::kGns) j["modes"] = p.constellation_modes();
  // A date or a time of day from the parser's bounded fields: 12 characters.
  char buf[32];
  const gps::UtcDate d = p.date();
  (void)snprintf(buf, sizeof(buf), "%04u-%02u-%02u", d.year, d.month, d.day);
  put("date", gps::kDate, std::string(buf));
  const gps::UtcTime t = p.time();
  (void)snprintf(buf, sizeof(buf), "%02u:%02u:%02u.%03u", t.hour, t.minute, t.second, t.millisecond);
  put("utc", gps::kTime, std::string(buf));
  return j;
}

nlohmann::ordered_json counters_json(const gps::Counters& c) {
  nlohmann::ordered_json j;
  j["chars"] = c.chars;
  j["passed_checksum"] = c.passed_checksum;
  j["failed_checksum"] = c.failed_checksum;
  j["with_fix"] = c.with_fix;
  j["malformed"] = c.malformed;
  j["overlong"] = c.overlong;
  j["torn"] = c.torn;
  j["impossible_no_fix"] = c.impossible_no_fix;
  // Every sentence the parser did not take, by reason: a bad wire shows as checksum and torn, a
  // receiver that speaks another dialect as syntax or unsupported.
  nlohmann::ordered_json r;
  r["checksum"] = c.failed_checksum;
  r["syntax"] = c.malformed;
  r["overlong"] = c.overlong;
  r["torn"] = c.torn;
  r["unsupported_talker"] = c.unsupported_talker;
  r["unsupported_type"] = c.unsupported_type;
  j["rejected"] = r;
  nlohmann::ordered_json out;
  out["counters"] = j;
  return out;
}

}  // namespace

// Errors (cli_io, docs/tools.md): one line "quad-nmea: ..." and exit 1 (input unreadable, track
// not writable, standard output lost) or 2 (command line).
int main(int argc, char** argv) try {
  CLI::App app{
      "Parses an NMEA 0183 stream with the flight code's parser (libs/gps) and prints one JSON "
      "object per GGA/RMC/GLL/GNS sentence (the values committed so far: talker, type, fix (a real "
      "satellite fix), quality, lat, lon in degrees, alt_m, speed_m_s, course_deg, sats, hdop, "
      "mode, variation_deg, date, utc; null when not received yet; GNS adds modes, one letter per "
      "constellation), then {\"counters\": ...} with \"rejected\" by reason (checksum, syntax, "
      "overlong, torn, unsupported_talker, unsupported_type). Exit status: 0 done, 1 input "
      "unreadable, 2 bad arguments, 3 --strict and the stream had bad sentences.",
      "quad-nmea"};
  app.set_version_flag("--version", QUAD_TOOL_VERSION);
  std::string input = "-";
  bool all = false, counters_only = false, strict = false;
  std::string track_png;
  app.add_option("file", input, "NMEA byte stream to read ('-' or none: standard input)");
  app.add_flag("--all", all, "Also print VTG and GSA sentences");
  app.add_flag("--counters-only", counters_only, "Print only the final counters");
  app.add_flag("--strict", strict, "Exit 3 if any sentence failed its checksum, was malformed, overlong or torn");
  app.add_option("--track", track_png, "Also write a PNG of the fixes, metres north/east of the first");
  int code = 0;
  if (!cli_io::parse(app, argc, argv, "quad-nmea", &code)) return code;

  cli_io::InputOptions stream;
  stream.what = "NMEA stream";
  stream.allow_stdin = true;
  stream.allow_binary = true;         // line noise is the parser's to count, not ours to refuse
  stream.allow_empty = input == "-";  // a quiet receiver; an empty file is a mistake
  cli_io::Input in(input, stream);

  gps::NmeaParser parser;
  gps::LocalFrame frame;
  std::vector<double> track_n, track_e;
  uint32_t last_fix_time_ms = gps::NmeaParser::kNever;
  std::vector<unsigned char> buffer(4096);
  size_t got;
  while ((got = in.read(buffer.data(), buffer.size())) > 0) {
    for (size_t i = 0; i < got; ++i) {
      if (!parser.encode(buffer[i], 0)) continue;
      const gps::Sentence s = parser.last_sentence();
      const bool fix_sentence =
          s == gps::Sentence::kGga || s == gps::Sentence::kRmc || s == gps::Sentence::kGll || s == gps::Sentence::kGns;
      if (!counters_only && (fix_sentence || all)) printf("%s\n", describe(parser).dump().c_str());
      // The fix sentences of one epoch carry the same position: plot it once.
      if (!track_png.empty() && fix_sentence && parser.has_fix() && parser.updated(gps::kLocation) &&
          (parser.location_time_of_day_ms() != last_fix_time_ms || last_fix_time_ms == gps::NmeaParser::kNever)) {
        last_fix_time_ms = parser.location_time_of_day_ms();
        if (!frame.has_origin()) frame.set_origin(parser.location());
        float n = 0, e = 0;
        frame.to_ne_m(parser.location(), n, e);
        track_n.push_back(n);
        track_e.push_back(e);
      }
      parser.clear_updated();
    }
  }
  printf("%s\n", counters_json(parser.counters()).dump().c_str());
  cli_io::check_stdout();

  if (!track_png.empty()) {
    if (track_n.empty()) throw cli_io::BadInput("no fix in the stream: nothing to plot in " + track_png);
    plot::Figure fig;
    fig.title = "GPS track (" + std::to_string(track_n.size()) + " epochs)";
    fig.height_px = 800;
    fig.width_px = 800;
    plot::Panel panel;
    panel.xlabel = "east of the first fix, m";
    panel.ylabel = "north of the first fix, m";
    panel.equal_axes = true;
    plot::Series series;
    series.title = "fixes";
    series.x = track_e;
    series.y = track_n;
    series.style = "linespoints";
    panel.series.push_back(series);
    fig.panels.push_back(panel);
    cli_io::Outputs files;
    std::string error;
    if (!plot::render_png(files.stage(track_png), fig, &error)) throw cli_io::BadInput(error);
    files.commit();
  }

  const gps::Counters& c = parser.counters();
  if (strict && (c.failed_checksum || c.malformed || c.overlong || c.torn)) return cli_io::kRefused;
  return 0;
} catch (const cli_io::Error& e) {
  return cli_io::fail("quad-nmea", e.code, e.what());
} catch (const std::exception& e) {
  return cli_io::fail("quad-nmea", cli_io::kBadInput, e.what());
}
