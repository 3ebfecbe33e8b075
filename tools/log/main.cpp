// SPDX-License-Identifier: BSD-3-Clause
// quad-log: the SD card flight log as a summary, CSV, plots, and the log files out of a card
// image. Exit status (docs/tools.md, tools/cli_io): 0 done, 1 bad input (unreadable, not a log,
// no FAT volume, nothing to extract), 2 command-line error. Outputs are all-or-nothing.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "cli_io.h"
#include "fat_image.h"
#include "log_format.h"
#include "log_reader.h"
#include "plot.h"

namespace {
namespace fs = std::filesystem;

using Failure = cli_io::BadInput;

std::vector<uint8_t> read_binary(const std::string& path, const char* what) {
  cli_io::InputOptions o;
  o.what = what;
  o.allow_binary = true;
  cli_io::Input in(path, o);
  std::string all = in.read_all();
  return std::vector<uint8_t>(all.begin(), all.end());
}

quadlog::Log load(const std::string& path) {
  std::vector<uint8_t> bytes = read_binary(path, "log");
  try {
    return quadlog::read_log(bytes);
  } catch (const std::exception& e) {
    throw Failure(path + ": " + e.what());
  }
}

const char* kEventNames[] = {"?",        "boot",         "armed",        "disarmed",
                             "failsafe", "failsafe-end", "sensor-fault", "sensor-recovered",
                             "rc-lost",  "rc-regained",  "script-start", "script-stop"};

const quadlog::RecordType& record_type(const quadlog::Log& log, const std::string& name) {
  const quadlog::RecordType* t = log.type_named(name);
  if (!t) throw Failure("the log has no " + name + " records");
  return *t;
}

std::vector<int> pick_columns(const quadlog::RecordType& t, const std::vector<std::string>& names) {
  std::vector<int> idx;
  if (names.empty()) {
    for (size_t i = 0; i < t.columns.size(); ++i) idx.push_back((int)i);
    return idx;
  }
  for (const std::string& n : names) {
    int i = t.column(n);
    if (i < 0) {
      std::string known;
      for (const auto& c : t.columns) {
        if (!known.empty()) known += ",";
        known += c.name;
      }
      std::string why = "no column '";
      why += n;
      why += "' in ";
      why += t.name;
      why += " (columns: ";
      why += known;
      why += ")";
      throw Failure(why);
    }
    idx.push_back(i);
  }
  return idx;
}

std::string number(double v, const quadlog::Column& c) {
  // One number: an integer raw value (< 2^32), a time in s with 6 decimals or 7 digits: < 32 bytes.
  char b[32];
  if (c.scale == 1.0 && c.storage != 'f') {
    (void)std::snprintf(b, sizeof b, "%.0f", v);
  } else if (c.name == "t_s") {
    (void)std::snprintf(b, sizeof b, "%.6f", v);
  } else {
    (void)std::snprintf(b, sizeof b, "%.7g", v);
  }
  return b;
}

int cmd_info(const std::string& path) {
  quadlog::Log log = load(path);
  const quadlog::RecordType& row = record_type(log, "ROW");
  auto rows = log.of_type(row.id);
  printf("log %s: format version %u, session 0x%08x\n", path.c_str(), log.version, log.session);
  printf("blocks: %u valid of %u (%s); %u torn or stale blocks dropped\n", log.blocks_valid, log.blocks_total,
         log.end_reason.c_str(), log.blocks_dropped);
  printf("rows: %zu kept, %u dropped by the writer\n", rows.size(), log.rows_dropped);
  if (rows.size() >= 2) {
    const int t = row.column("t_s");
    double t0 = rows.front()->values[t], t1 = rows.back()->values[t];
    double dt_med;
    std::vector<double> d;
    for (size_t i = 1; i < rows.size(); ++i) d.push_back(rows[i]->values[t] - rows[i - 1]->values[t]);
    std::vector<double> s = d;
    std::nth_element(s.begin(), s.begin() + (std::ptrdiff_t)(s.size() / 2), s.end());
    dt_med = s[s.size() / 2];
    size_t gaps = 0;
    for (double x : d) gaps += x > 1.5 * dt_med;
    printf("duration: %.3f s (t = %.3f .. %.3f s), rate %.2f Hz, %zu gaps over 1.5 periods\n", t1 - t0, t0, t1,
           dt_med > 0 ? 1.0 / dt_med : 0.0, gaps);
    const int ov = row.column("overruns");
    if (ov >= 0) printf("loop overruns: %.0f\n", rows.back()->values[ov] - rows.front()->values[ov]);
  }
  if (const quadlog::RecordType* st = log.type_named("STATUS")) {
    auto s = log.of_type(st->id);
    const int sf = st->column("stack_free");
    if (!s.empty() && sf >= 0) {
      double low = s.front()->values[sf];
      for (auto* r : s) low = std::min(low, r->values[sf]);
      if (low > 0) {
        printf("stack: %.0f bytes never used (lowest of %zu status records)\n", low, s.size());
      } else {
        printf("stack: not measured (0 in every status record: a host run, or the stack reached the static data)\n");
      }
    }
  }
  if (const quadlog::RecordType* gt = log.type_named("GPS")) printf("gps fixes: %zu\n", log.of_type(gt->id).size());
  if (const quadlog::RecordType* et = log.type_named("EVENT")) {
    auto ev = log.of_type(et->id);
    printf("events: %zu\n", ev.size());
    const int t = et->column("t_s"), code = et->column("event"), a = et->column("a"), b = et->column("b");
    for (auto* r : ev) {
      int c = (int)r->values[code];
      const char* name = c > 0 && c < (int)(sizeof kEventNames / sizeof kEventNames[0]) ? kEventNames[c] : "?";
      printf("  %10.3f s  %-16s a=%.0f b=%.0f", r->values[t], name, r->values[a], r->values[b]);
      if (c == 10 || c == 11) {  // script start/stop: a = script_kind, b = axis + 256 x item (docs/logging.md)
        static const char* kinds[] = {"none", "chirp", "doublet", "mission"};
        static const char* axes[] = {"roll", "pitch", "yaw"};
        const int kind = (int)r->values[a], axis = (int)r->values[b] % 256, item = (int)r->values[b] / 256;
        if (kind >= 1 && kind <= 3 && axis >= 0 && axis <= 2) {
          printf("  (%s%s%s, item %d)", kinds[kind], kind == 3 ? "" : " ", kind == 3 ? "" : axes[axis], item);
        }
      }
      printf("\n");
    }
  }
  return 0;
}

int cmd_csv(const std::string& path, const std::string& out_path, const std::vector<std::string>& names,
            const std::string& type_name) {
  quadlog::Log log = load(path);
  const quadlog::RecordType& t = record_type(log, type_name);
  std::vector<int> idx = pick_columns(t, names);
  std::ostringstream text;
  text << "# quad-log csv " << fs::path(path).filename().string() << ": " << t.name << " records, format version "
       << (int)log.version << ", " << log.blocks_valid << " valid blocks (" << log.end_reason << "), "
       << log.rows_dropped << " rows dropped by the writer\n";
  text << "# units";
  for (int i : idx) text << "," << (t.columns[i].unit.empty() ? "-" : t.columns[i].unit);
  text << "\n";
  for (size_t k = 0; k < idx.size(); ++k) text << (k ? "," : "") << t.columns[idx[k]].name;
  text << "\n";
  for (const quadlog::Record* r : log.of_type(t.id)) {
    for (size_t k = 0; k < idx.size(); ++k) {
      text << (k ? "," : "") << number(r->values[idx[k]], t.columns[idx[k]]);
    }
    text << "\n";
  }
  cli_io::write_file(out_path.empty() ? "-" : out_path, text.str());
  return 0;
}

int cmd_plot(const std::string& path, const std::string& png, const std::vector<std::string>& names) {
  quadlog::Log log = load(path);
  const quadlog::RecordType& t = record_type(log, "ROW");
  std::vector<int> idx = pick_columns(t, names);
  const int tc = t.column("t_s");
  auto rows = log.of_type(t.id);
  if (rows.empty()) throw Failure("the log has no rows to plot");
  plot::Figure fig;
  fig.title = fs::path(path).filename().string();
  for (int i : idx) {
    plot::Panel p;
    p.xlabel = "t [s]";
    p.ylabel = t.columns[i].name + (t.columns[i].unit.empty() ? "" : " [" + t.columns[i].unit + "]");
    plot::Series s;
    s.title = t.columns[i].name;
    for (auto* r : rows) {
      s.x.push_back(r->values[tc]);
      s.y.push_back(r->values[i]);
    }
    p.series.push_back(std::move(s));
    fig.panels.push_back(std::move(p));
  }
  cli_io::Outputs outputs;
  std::string error;
  if (!plot::render_png(outputs.stage(png), fig, &error)) throw Failure(error);
  outputs.commit();
  return 0;
}

int cmd_extract(const std::string& image, const std::string& dir, bool all) {
  std::vector<uint8_t> bytes = read_binary(image, "card image");
  std::unique_ptr<quadlog::FatImage> fat;
  try {
    fat = std::make_unique<quadlog::FatImage>(std::move(bytes));
  } catch (const std::exception& e) {
    throw Failure(image + ": " + e.what());
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Failure("cannot create " + dir + ": " + ec.message());
  int n = 0;
  cli_io::Outputs outputs;
  std::string listing;
  for (const quadlog::FatFile& f : fat->root_files()) {
    bool is_log = f.name.size() == 12 && f.name.compare(0, 3, "LOG") == 0 && f.name.compare(8, 4, ".BIN") == 0;
    if (!is_log && !all) continue;
    std::vector<uint8_t> data;
    try {
      data = fat->read(f);
    } catch (const std::exception& e) {
      throw Failure(image + ": " + e.what());
    }
    std::string note;
    if (is_log) {
      try {
        quadlog::Log log = quadlog::read_log(data);
        // Only the valid prefix: the pre-allocated rest is blank or stale.
        data.resize((size_t)log.blocks_valid * logger::format::kBlockBytes);
        note = std::to_string(log.blocks_valid) + " valid blocks, " + std::to_string(log.of_type(1).size()) +
               " rows (" + log.end_reason + ")";
        if (log.blocks_dropped) note += ", " + std::to_string(log.blocks_dropped) + " torn/stale blocks dropped";
      } catch (const std::exception&) {
        note = "no log data (never written)";
        data.clear();
      }
    }
    outputs.add((fs::path(dir) / f.name).string(), std::string(data.begin(), data.end()));
    listing += f.name + ": " + std::to_string(data.size()) + " bytes" + (note.empty() ? "" : ", ") + note + "\n";
    ++n;
  }
  if (n == 0) throw Failure(image + ": no LOGnnnnn.BIN files in the root directory");
  outputs.commit();
  (void)fputs(listing.c_str(), stdout);  // the files are written; this only lists them, as printf would
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{
      "Reads the quadcopter's SD card flight log (docs/logging.md). Exit status: 0 done, 1 bad input "
      "(unreadable file, not a log, no FAT16/FAT32 volume, no log on the card), 2 bad arguments.",
      "quad-log"};
  app.set_version_flag("--version", QUAD_TOOL_VERSION);
  app.require_subcommand(1);
  std::string log_path, out_path, png, image, dir = ".", type_name = "ROW";
  std::vector<std::string> columns;
  bool all = false;
  auto* info = app.add_subcommand("info", "Duration, rate, rows, dropped rows, overruns, gaps, events");
  info->add_option("log", log_path, "LOGnnnnn.BIN")->required();
  auto* csv = app.add_subcommand("csv", "The records as CSV: a '# units' line, a header row, one row per record");
  csv->add_option("log", log_path, "LOGnnnnn.BIN")->required();
  csv->add_option("-o,--output", out_path, "CSV file (default: standard output)");
  csv->add_option("--columns", columns, "Columns to write (default: all)")->delimiter(',');
  csv->add_option("--type", type_name, "Record type: ROW (default), GPS, EVENT, STATUS");
  auto* plt = app.add_subcommand("plot", "Columns of the rows against time, one panel each, as a PNG");
  plt->add_option("log", log_path, "LOGnnnnn.BIN")->required();
  plt->add_option("--columns", columns, "Columns to plot")->delimiter(',')->required();
  plt->add_option("-o,--output", png, "PNG file")->required();
  auto* ext = app.add_subcommand("extract", "The LOGnnnnn.BIN files of a card image (FAT16/FAT32), valid part only");
  ext->add_option("image", image, "Card image (dd of the whole card or of its partition)")->required();
  ext->add_option("-o,--output", dir, "Directory for the files (default: .)");
  ext->add_flag("--all", all, "Every file of the root directory, not only the logs");
  int code = 0;
  if (!cli_io::parse(app, argc, argv, "quad-log", &code)) return code;
  return cli_io::run("quad-log", [&]() -> int {
    if (*info) return cmd_info(log_path);
    if (*csv) return cmd_csv(log_path, out_path, columns, type_name);
    if (*plt) return cmd_plot(log_path, png, columns);
    return cmd_extract(image, dir, all);
  });
} catch (const std::exception& e) {  // setting up the command line: still one line, exit 1
  return cli_io::fail("quad-log", cli_io::kBadInput, e.what());
}
