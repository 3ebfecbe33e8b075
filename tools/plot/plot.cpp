// SPDX-License-Identifier: BSD-3-Clause
#include "plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

namespace plot {
namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "\"";
}

bool fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

std::string gnuplot_binary() {
  const char* env = std::getenv("QUAD_GNUPLOT");
  return env && *env ? env : "gnuplot";
}

}  // namespace

bool render_png(const std::string& png_path, const Figure& figure, std::string* error) {
  if (figure.panels.empty()) return fail(error, "plot: a figure needs at least one panel");
  const std::string base = png_path + ".tmp" + std::to_string(getpid());
  const std::string data_path = base + ".dat";
  const std::string script_path = base + ".gp";
  // The two scratch files are removed on every way out; a removal that fails leaves a stray
  // .tmp file, never a wrong figure, so its result is not needed.

  std::ofstream data(data_path);
  if (!data) return fail(error, "plot: cannot write " + data_path);
  data.precision(10);
  for (const Panel& p : figure.panels) {
    for (const Series& s : p.series) {
      if (s.x.empty() || s.x.size() != s.y.size()) {
        (void)std::remove(data_path.c_str());
        return fail(error, "plot: series '" + s.title + "' has " + std::to_string(s.x.size()) + " x and " +
                               std::to_string(s.y.size()) + " y values");
      }
      for (size_t i = 0; i < s.x.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
          (void)std::remove(data_path.c_str());
          return fail(error, "plot: series '" + s.title + "' has a non-finite value at point " + std::to_string(i));
        }
        data << s.x[i] << ' ' << s.y[i] << '\n';
      }
      data << "\n\n";
    }
  }
  data.close();

  const int columns = std::max(1, figure.columns);
  const int rows = ((int)figure.panels.size() + columns - 1) / columns;
  const int height = figure.height_px > 0 ? figure.height_px : 320 * rows;
  std::ostringstream gp;
  gp << "set terminal pngcairo size " << figure.width_px << "," << height << " font 'Sans,10' noenhanced\n";
  gp << "set output " << quote(png_path) << "\n";
  gp << "set grid\nset key top right\n";
  gp << "set multiplot layout " << rows << "," << columns;
  if (!figure.title.empty()) gp << " title " << quote(figure.title);
  gp << "\n";
  int index = 0;
  for (const Panel& p : figure.panels) {
    gp << "set title " << quote(p.title) << "\n";
    gp << "set xlabel " << quote(p.xlabel) << "\nset ylabel " << quote(p.ylabel) << "\n";
    gp << (p.log_x ? "set logscale x\n" : "unset logscale x\n");
    gp << (p.equal_axes ? "set size ratio -1\n" : "set size noratio\n");
    if (p.x_min != 0 || p.x_max != 0) {
      gp << "set xrange [" << p.x_min << ":" << p.x_max << "]\n";
    } else {
      gp << "set autoscale x\n";
    }
    if (p.y_min != 0 || p.y_max != 0) {
      gp << "set yrange [" << p.y_min << ":" << p.y_max << "]\n";
    } else {
      gp << "set autoscale y\n";
    }
    gp << "plot ";
    for (size_t i = 0; i < p.series.size(); ++i) {
      const Series& s = p.series[i];
      if (i) gp << ", ";
      gp << quote(data_path) << " index " << index++ << " using 1:2 with " << s.style << " lw " << s.line_width
         << " title " << quote(s.title);
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  std::ofstream script(script_path);
  script << gp.str();
  script.close();

  const std::string cmd = gnuplot_binary() + " " + quote(script_path) + " 2>&1";
  std::string output;
  // NOLINTNEXTLINE(cert-env33-c): the shell is for 2>&1; it runs our gnuplot on our quoted scratch file
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) {
    (void)std::remove(data_path.c_str());
    (void)std::remove(script_path.c_str());
    return fail(error, "plot: cannot run " + gnuplot_binary());
  }
  char buf[256];
  while (fgets(buf, sizeof buf, pipe)) output += buf;
  int status = pclose(pipe);
  (void)std::remove(data_path.c_str());
  (void)std::remove(script_path.c_str());
  if (status != 0) {
    std::string first_line = output.substr(0, output.find('\n'));
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) first_line = "gnuplot not found";
    return fail(error, "plot: gnuplot failed: " + first_line);
  }
  std::ifstream check(png_path, std::ios::binary);
  char sig[8] = {};
  check.read(sig, 8);
  if (!check || std::string(sig + 1, 3) != "PNG") return fail(error, "plot: gnuplot wrote no PNG");
  return true;
}

}  // namespace plot
