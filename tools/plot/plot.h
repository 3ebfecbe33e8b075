// SPDX-License-Identifier: BSD-3-Clause
// plot.h - figures as PNG through gnuplot, for the host tools (Bode and coherence plots, time
// histories, flight tracks). One figure is a stack of panels sharing the width of the image.
#pragma once

#include <string>
#include <vector>

namespace plot {

struct Series {
  std::string title;
  std::vector<double> x;
  std::vector<double> y;
  std::string style = "lines";  // gnuplot "with" clause: lines, points, linespoints, steps
  int line_width = 2;
};

struct Panel {
  std::string title;
  std::string xlabel;
  std::string ylabel;
  bool log_x = false;
  bool equal_axes = false;      // same scale on x and y (flight tracks)
  double y_min = 0, y_max = 0;  // both 0: autoscale
  std::vector<Series> series;
  double x_min = 0, x_max = 0;  // both 0: autoscale (a log axis then rounds to whole decades)
};

struct Figure {
  std::string title;
  int width_px = 1000;
  int height_px = 0;  // 0: 320 px per panel (per row of panels)
  int columns = 1;    // panels fill a grid row by row, this many across
  std::vector<Panel> panels;
};

// Writes `png_path` with gnuplot (QUAD_GNUPLOT, else "gnuplot" from PATH). The data and script
// go to temporary files next to the PNG and are removed afterwards. Returns false and a one-line
// reason in *error if gnuplot is missing or fails, a series has no points or mismatched x/y,
// or a value is not finite.
bool render_png(const std::string& png_path, const Figure& figure, std::string* error);

}  // namespace plot
