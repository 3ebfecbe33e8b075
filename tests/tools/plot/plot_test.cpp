// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "plot.h"

namespace {

std::string temp_png(const char* name) { return std::string(::testing::TempDir()) + name; }

TEST(Plot, RendersAStackOfPanelsToPng) {
  plot::Figure f;
  f.title = "Bode";
  plot::Panel mag;
  mag.title = "magnitude";
  mag.xlabel = "rad/s";
  mag.ylabel = "dB";
  mag.log_x = true;
  plot::Series s;
  s.title = "H";
  for (int i = 1; i <= 50; ++i) {
    s.x.push_back(0.1 * i);
    s.y.push_back(-20 * std::log10(1 + 0.1 * i));
  }
  mag.series.push_back(s);
  f.panels.push_back(mag);
  f.panels.push_back(plot::Panel{"phase", "rad/s", "deg", true, false, -180, 0, {s}});
  std::string path = temp_png("plot_ok.png");
  std::string err;
  ASSERT_TRUE(plot::render_png(path, f, &err)) << err;
  std::ifstream in(path, std::ios::binary);
  char sig[8];
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  in.seekg(0, std::ios::end);
  EXPECT_GT(in.tellg(), 2000);
  std::remove(path.c_str());
}

TEST(Plot, RejectsMismatchedAndNonFiniteSeries) {
  plot::Figure f;
  plot::Panel p;
  plot::Series s;
  s.x = {1, 2, 3};
  s.y = {1, 2};
  p.series.push_back(s);
  f.panels.push_back(p);
  std::string err;
  EXPECT_FALSE(plot::render_png(temp_png("bad.png"), f, &err));
  EXPECT_NE(err.find("3 x and 2 y"), std::string::npos) << err;
  f.panels[0].series[0].y = {1, NAN, 3};
  EXPECT_FALSE(plot::render_png(temp_png("bad.png"), f, &err));
  EXPECT_NE(err.find("non-finite"), std::string::npos) << err;
  EXPECT_FALSE(plot::render_png(temp_png("bad.png"), plot::Figure{}, &err));
}

TEST(Plot, MissingGnuplotIsAClearError) {
  plot::Figure f;
  f.panels.push_back(plot::Panel{"t", "x", "y", false, false, 0, 0, {plot::Series{"s", {0, 1}, {0, 1}}}});
  setenv("QUAD_GNUPLOT", "/nonexistent/gnuplot", 1);
  std::string err;
  EXPECT_FALSE(plot::render_png(temp_png("nognuplot.png"), f, &err));
  unsetenv("QUAD_GNUPLOT");
  EXPECT_NE(err.find("gnuplot"), std::string::npos) << err;
}

}  // namespace
