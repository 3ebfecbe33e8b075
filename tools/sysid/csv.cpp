// SPDX-License-Identifier: BSD-3-Clause
// Logs: CSV reading and segment extraction (column choice, window, uniform time).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

#include "cli_io.h"
#include "sysid.h"

namespace sysid {
namespace {

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r' || s[b] == '"')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r' || s[e - 1] == '"')) --e;
  return s.substr(b, e - b);
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string field;
  for (char c : line) {
    if (c == sep) {
      out.push_back(trim(field));
      field.clear();
    } else {
      field.push_back(c);
    }
  }
  out.push_back(trim(field));
  return out;
}

double parse_number(const std::string& field) {
  if (field.empty()) return NAN;
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0') return NAN;
  return v;
}

bool skip_line(const std::string& line) {
  std::string t = trim(line);
  return t.empty() || t[0] == '#';
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// A value this large overflows the spectra (its square is inf): refused where it is, not as an
// empty band later.
constexpr double kMaxMagnitude = 1e100;

// The columns as a list for a message: at most a few, each short.
std::string column_list(const std::vector<std::string>& names) {
  std::string have;
  for (size_t i = 0; i < names.size() && i < 12; ++i) {
    have += (i ? ", " : "") + (names[i].size() > 24 ? cli_io::excerpt(names[i], 24) : names[i]);
  }
  if (names.size() > 12) have += ", ... (" + std::to_string(names.size()) + " columns)";
  return have;
}

// Lines from a stream or from cli_io::Input.
using NextLine = std::function<bool(std::string*)>;

Table parse_lines(const NextLine& next, const std::string& source, std::string* note);

}  // namespace

std::string window_error(const SegmentRequest& req) {
  if (req.has_t0 && req.has_t1 && !(req.t1_s > req.t0_s)) {
    return "--t1 (" + fmt(req.t1_s) + ") must be after --t0 (" + fmt(req.t0_s) + ")";
  }
  return "";
}

int Table::find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return (int)i;
  }
  return -1;
}

Table parse_csv(std::istream& in, const std::string& source, std::string* note) {
  return parse_lines([&in](std::string* line) { return (bool)std::getline(in, *line); }, source, note);
}

namespace {

Table parse_lines(const NextLine& next, const std::string& source, std::string* note) {
  Table t;
  t.source = source;
  std::string line;
  int line_no = 0;
  char sep = ',';
  while (next(&line)) {
    ++line_no;
    if (skip_line(line)) continue;
    if (line.find(',') != std::string::npos) {
      sep = ',';
    } else if (line.find(';') != std::string::npos) {
      sep = ';';
    } else if (line.find('\t') != std::string::npos) {
      sep = '\t';
    }
    t.names = split(line, sep);
    break;
  }
  if (t.names.empty()) throw Error(source + ": no header row (the file is empty)");
  for (size_t i = 0; i < t.names.size(); ++i) {
    if (t.names[i].empty()) throw Error(source + ": header column " + std::to_string(i + 1) + " has no name");
    for (size_t j = 0; j < i; ++j) {
      if (t.names[j] == t.names[i]) {
        throw Error(source + ": column " + cli_io::excerpt(t.names[i]) + " appears twice in the header");
      }
    }
  }
  t.columns.assign(t.names.size(), {});
  int short_line = 0;
  size_t short_fields = 0;
  while (next(&line)) {
    ++line_no;
    if (skip_line(line)) continue;
    if (short_line) {
      throw Error(source + ":" + std::to_string(short_line) + ": " + std::to_string(short_fields) +
                  " fields, the header has " + std::to_string(t.names.size()));
    }
    std::vector<std::string> fields = split(line, sep);
    if (fields.size() > t.names.size()) {
      throw Error(source + ":" + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                  " fields, the header has " + std::to_string(t.names.size()));
    }
    if (fields.size() < t.names.size()) {
      // Only acceptable as the last line (a torn final write); decided when the next line comes.
      short_line = line_no;
      short_fields = fields.size();
      continue;
    }
    for (size_t c = 0; c < fields.size(); ++c) t.columns[c].push_back(parse_number(fields[c]));
    t.line.push_back(line_no);
  }
  if (short_line && note) {
    *note = source + ":" + std::to_string(short_line) + ": incomplete last line dropped (" +
            std::to_string(short_fields) + " of " + std::to_string(t.names.size()) + " fields)";
  }
  if (t.rows() == 0) throw Error(source + ": no data rows after the header");
  return t;
}

}  // namespace

Table read_csv(const std::string& path, std::string* note) {
  cli_io::InputOptions options;
  options.what = "log";
  try {
    cli_io::Input in(path, options);
    return parse_lines([&in](std::string* line) { return in.next_line(line); }, path, note);
  } catch (const cli_io::Error& e) {
    throw Error(e.what());
  }
}

Segment extract_segment(const Table& table, const SegmentRequest& req) {
  const std::string& src = table.source;
  auto column = [&](const std::string& name, const char* role) {
    int c = table.find(name);
    if (c < 0) {
      throw Error(src + ": no " + role + " column " + cli_io::excerpt(name) + " (columns: " + column_list(table.names) +
                  ")");
    }
    return c;
  };
  int ti = -1;
  if (!req.time.empty()) {
    ti = column(req.time, "time");
  } else {
    for (const char* n : {"t_s", "time_s", "t", "time"}) {
      if ((ti = table.find(n)) >= 0) break;
    }
    if (ti < 0) throw Error(src + ": no time column (t_s, time_s, t or time): name it with --time");
  }
  const int ui = column(req.input, "input");
  const int yi = column(req.output, "output");
  if (!window_error(req).empty()) throw Error(window_error(req));

  const std::vector<double>& t = table.columns[ti];
  std::vector<double> ts, us, ys;
  double t_first = NAN, t_last = NAN;
  for (size_t r = 0; r < table.rows(); ++r) {
    const double tr = t[r];
    const int line = table.line[r];
    if (!std::isfinite(tr)) {
      throw Error(src + ":" + std::to_string(line) + ": time column '" + table.names[ti] + "' is not a finite number");
    }
    if (std::fabs(tr) > kMaxMagnitude) {
      throw Error(src + ":" + std::to_string(line) + ": time " + fmt(tr) + " s is too large to be a time");
    }
    if (std::isnan(t_first)) t_first = tr;
    t_last = tr;
    if (req.has_t0 && tr < req.t0_s) continue;
    if (req.has_t1 && tr > req.t1_s) continue;
    const double u = table.columns[ui][r], y = table.columns[yi][r];
    if (!std::isfinite(u)) {
      throw Error(src + ":" + std::to_string(line) + ": input '" + req.input + "' is NaN or not a number");
    }
    if (!std::isfinite(y)) {
      throw Error(src + ":" + std::to_string(line) + ": output '" + req.output + "' is NaN or not a number");
    }
    for (const auto& v :
         {std::make_pair(u, "input '" + req.input + "'"), std::make_pair(y, "output '" + req.output + "'")}) {
      if (std::fabs(v.first) > kMaxMagnitude) {
        throw Error(src + ":" + std::to_string(line) + ": " + v.second + " is " + fmt(v.first) +
                    ", too large to analyse (beyond +-" + fmt(kMaxMagnitude) + "; check the column's units)");
      }
    }
    if (!ts.empty() && !(tr > ts.back())) {
      throw Error(src + ":" + std::to_string(line) + ": time does not increase (" + fmt(tr) + " s after " +
                  fmt(ts.back()) + " s)");
    }
    ts.push_back(tr);
    us.push_back(u);
    ys.push_back(y);
  }
  // The window in words: "the log", "the window from 5 s to the end of the log", ...
  std::string window = "the log";
  if (req.has_t0 && req.has_t1) {
    window = "the window " + fmt(req.t0_s) + " to " + fmt(req.t1_s) + " s";
  } else if (req.has_t0) {
    window = "the window from " + fmt(req.t0_s) + " s to the end of the log";
  } else if (req.has_t1) {
    window = "the window up to " + fmt(req.t1_s) + " s";
  }
  if (ts.empty()) {
    throw Error(window + " holds no samples (the log spans " + fmt(t_first) + " to " + fmt(t_last) + " s)");
  }
  if (ts.size() < std::max<size_t>(req.min_samples, 3)) {
    const std::string span = req.has_t0 && req.has_t1 ? "" : " (" + fmt(ts.front()) + " to " + fmt(ts.back()) + " s)";
    throw Error(window + " holds " + std::to_string(ts.size()) + " samples" + span + ", at least " +
                std::to_string(std::max<size_t>(req.min_samples, 3)) + " are needed");
  }

  // Sample spacing: uniform, jittered (resample) or with gaps (refuse).
  std::vector<double> dts(ts.size() - 1);
  for (size_t i = 0; i + 1 < ts.size(); ++i) dts[i] = ts[i + 1] - ts[i];
  std::vector<double> sorted = dts;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double dt = sorted[sorted.size() / 2];
  double jitter = 0;
  for (size_t i = 0; i < dts.size(); ++i) {
    if (dts[i] > kMaxGapSteps * dt) {
      throw Error(src + ": a gap of " + fmt(dts[i]) + " s (" + fmt(dts[i] / dt) + " sample steps) after t = " +
                  fmt(ts[i]) + " s; interpolating across it would invent data: choose a window without it");
    }
    jitter = std::max(jitter, std::fabs(dts[i] - dt) / dt);
  }

  Segment seg;
  seg.jitter = jitter;
  if (jitter <= 1e-3) {
    // Uniform to logging precision: keep the samples, use the mean step.
    seg.dt_s = (ts.back() - ts.front()) / (double)(ts.size() - 1);
    seg.t_s = ts;
    seg.input = us;
    seg.output = ys;
  } else {
    seg.dt_s = dt;
    seg.resampled = true;
    const size_t n = (size_t)std::floor((ts.back() - ts.front()) / dt + 1e-9) + 1;
    size_t j = 0;
    for (size_t k = 0; k < n; ++k) {
      const double tk = ts.front() + (double)k * dt;
      while (j + 2 < ts.size() && ts[j + 1] < tk) ++j;
      const double a = std::min(1.0, std::max(0.0, (tk - ts[j]) / (ts[j + 1] - ts[j])));
      seg.t_s.push_back(tk);
      seg.input.push_back(us[j] + a * (us[j + 1] - us[j]));
      seg.output.push_back(ys[j] + a * (ys[j + 1] - ys[j]));
    }
  }

  auto spread = [](const std::vector<double>& v) {
    auto mm = std::minmax_element(v.begin(), v.end());
    return *mm.second - *mm.first;
  };
  auto scale = [](const std::vector<double>& v) {
    double m = 0;
    for (double x : v) m = std::max(m, std::fabs(x));
    return m;
  };
  if (req.require_excited_input && spread(seg.input) <= 1e-9 * std::max(1.0, scale(seg.input))) {
    throw Error("input '" + req.input + "' is constant over the window " + window + ": nothing excites the system");
  }
  if (req.require_varying_output && spread(seg.output) <= 1e-9 * std::max(1.0, scale(seg.output))) {
    throw Error("output '" + req.output + "' is constant over the window " + window +
                ": it does not respond to the input");
  }
  return seg;
}

}  // namespace sysid
