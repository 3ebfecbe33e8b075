// SPDX-License-Identifier: BSD-3-Clause
// Frequency response: overlapped Hann-windowed FFT averaging at several window lengths (CIFER
// FRESPID), combined per frequency into one composite weighted towards the window with the
// lowest random error (COMPOSITE).
#include <algorithm>
#include <cmath>
#include <sstream>

#include <unsupported/Eigen/FFT>

#include "sysid.h"
#include "sysid_common.h"

namespace sysid {
namespace {

using detail::cd;
using detail::fmt;
using detail::kPi;

size_t next_pow2(size_t n) {
  size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// Auto- and cross-spectra of one window length, interpolated onto the common grid.
struct WindowSpectra {
  double length_s = 0;
  double averages = 0;     // effective independent averages (Welch)
  double w_low_rad_s = 0;  // lowest frequency this window resolves
  std::vector<double> gxx, gyy;
  std::vector<cd> gxy;
  std::vector<bool> valid;
};

// Whether the record starts and ends in trim (input steady over the first and last half
// second), and the trim values there.
struct Edges {
  bool start = false, end = false;
  double u0 = 0, y0 = 0, u1 = 0, y1 = 0;
};

Edges find_edges(const std::vector<double>& u, const std::vector<double>& y, double dt) {
  const size_t n = u.size();
  const size_t len = std::max<size_t>(2, std::min<size_t>(n / 4, (size_t)std::lround(0.5 / dt)));
  auto mean = [](const std::vector<double>& v, size_t a, size_t b) {
    double m = 0;
    for (size_t i = a; i < b; ++i) m += v[i];
    return m / (double)(b - a);
  };
  auto spread = [&](size_t a, size_t b) {
    const double m = mean(u, a, b);
    double s = 0;
    for (size_t i = a; i < b; ++i) s += (u[i] - m) * (u[i] - m);
    return std::sqrt(s / (double)(b - a));
  };
  const double whole = spread(0, n);
  Edges e;
  e.u0 = mean(u, 0, len);
  e.y0 = mean(y, 0, len);
  e.u1 = mean(u, n - len, n);
  e.y1 = mean(y, n - len, n);
  e.start = spread(0, len) <= 0.1 * whole;
  e.end = spread(n - len, n) <= 0.1 * whole;
  return e;
}

WindowSpectra window_spectra(const std::vector<double>& u, const std::vector<double>& y, double dt, size_t len,
                             double overlap, const Edges& edges, const std::vector<double>& grid) {
  WindowSpectra ws;
  const size_t n = u.size();
  const size_t hop = std::max<size_t>(1, (size_t)std::lround((double)len * (1.0 - overlap)));
  const size_t segments = (n - len) / hop + 1;
  ws.length_s = (double)len * dt;
  // Two periods of the lowest frequency inside the window: below that the Hann main lobe
  // (half-width 2 bins) mixes in the mean and slow trends.
  ws.w_low_rad_s = 2.0 * 2.0 * kPi / ws.length_s;

  std::vector<double> win(len);
  double win_sq = 0;
  for (size_t i = 0; i < len; ++i) {
    win[i] = 0.5 - 0.5 * std::cos(2.0 * kPi * (double)i / (double)len);  // periodic Hann
    win_sq += win[i] * win[i];
  }
  // Welch: overlapped segments are correlated; rho(j) is the window's overlap correlation at
  // a shift of j hops, and the variance of the average is that of K/(1 + 2 sum (1-j/K) rho^2)
  // independent segments. K counts the windows that fit inside the record: the padded ones
  // below add coverage at the ends, not independent data.
  double corr = 0;
  for (size_t j = 1; j < segments && j * hop < len; ++j) {
    double r = 0;
    for (size_t i = 0; i + j * hop < len; ++i) r += win[i] * win[i + j * hop];
    r /= win_sq;
    corr += (1.0 - (double)j / (double)segments) * r * r;
  }
  ws.averages = (double)segments / (1.0 + 2.0 * corr);

  // Zero-padding to 4x the window samples the spectrum finely enough to interpolate it
  // linearly onto the log-spaced grid.
  const size_t nfft = next_pow2(4 * len);
  const size_t half = nfft / 2;
  std::vector<double> sxx(half + 1, 0.0), syy(half + 1, 0.0);
  std::vector<cd> sxy(half + 1, 0.0);
  Eigen::FFT<double> fft;
  std::vector<cd> z(nfft), zf;
  // A record that starts (ends) in trim is extended there with its trim values, so that every
  // sample falls under the same number of overlapping windows: at 75 % overlap the squared
  // Hann windows then sum to a constant, and a chirp's passage through a frequency is weighted
  // alike in input and output although the output lags. Without it the long windows, which
  // meet a record edge in most of their segments, misread |H| by a dB or more where the chirp
  // spends its time near an edge. An edge that is not in trim is left alone: a constant there
  // would be a step the data never had.
  const size_t pad = len - hop;
  const size_t pad0 = edges.start ? pad : 0, pad1 = edges.end ? pad : 0;
  std::vector<double> up(n + pad0 + pad1), yp(n + pad0 + pad1);
  for (size_t i = 0; i < up.size(); ++i) {
    if (i < pad0) {
      up[i] = edges.u0;
      yp[i] = edges.y0;
    } else if (i - pad0 >= n) {
      up[i] = edges.u1;
      yp[i] = edges.y1;
    } else {
      up[i] = u[i - pad0];
      yp[i] = y[i - pad0];
    }
  }
  const size_t psegs = (up.size() - len) / hop + 1;
  double w_data = 0;  // squared window weight that falls on logged samples
  for (size_t s = 0; s < psegs; ++s) {
    const size_t start = s * hop;
    for (size_t i = 0; i < len; ++i) {
      if (start + i >= pad0 && start + i < pad0 + n) w_data += win[i] * win[i];
    }
    double mu = 0, my = 0;
    for (size_t i = 0; i < len; ++i) {
      mu += up[start + i];
      my += yp[start + i];
    }
    mu /= (double)len;
    my /= (double)len;
    std::fill(z.begin(), z.end(), cd(0, 0));
    // Both real signals in one complex transform: z = x + j y.
    for (size_t i = 0; i < len; ++i) z[i] = cd((up[start + i] - mu) * win[i], (yp[start + i] - my) * win[i]);
    fft.fwd(zf, z);
    for (size_t k = 0; k <= half; ++k) {
      const cd a = zf[k], b = std::conj(zf[(nfft - k) % nfft]);
      const cd xk = 0.5 * (a + b);
      const cd yk = cd(0, -0.5) * (a - b);
      sxx[k] += std::norm(xk);
      syy[k] += std::norm(yk);
      sxy[k] += std::conj(xk) * yk;
    }
  }
  // One-sided densities per rad/s (the scale cancels in H and the coherence).
  const double scale = 2.0 * dt / w_data / (2.0 * kPi);
  ws.gxx.assign(grid.size(), 0.0);
  ws.gyy.assign(grid.size(), 0.0);
  ws.gxy.assign(grid.size(), 0.0);
  ws.valid.assign(grid.size(), false);
  for (size_t g = 0; g < grid.size(); ++g) {
    if (grid[g] < ws.w_low_rad_s * (1 - 1e-9)) continue;
    const double bin = grid[g] * (double)nfft * dt / (2.0 * kPi);
    const size_t k = (size_t)std::floor(bin);
    if (k + 1 > half) continue;
    const double f = bin - (double)k;
    ws.gxx[g] = scale * ((1 - f) * sxx[k] + f * sxx[k + 1]);
    ws.gyy[g] = scale * ((1 - f) * syy[k] + f * syy[k + 1]);
    ws.gxy[g] = scale * ((1 - f) * sxy[k] + f * sxy[k + 1]);
    ws.valid[g] = true;
  }
  return ws;
}

double coherence_of(double gxx, double gyy, cd gxy) {
  if (!(gxx > 0) || !(gyy > 0)) return 0;
  return std::min(1.0, std::norm(gxy) / (gxx * gyy));
}

}  // namespace

double random_error(double coherence, double averages) {
  const double g2 = std::min(1.0, std::max(0.0, coherence));
  if (g2 <= 0 || !(averages > 0)) return INFINITY;
  return std::sqrt(1.0 - g2) / (std::sqrt(g2) * std::sqrt(2.0 * averages));
}

double random_error_few_averages(double coherence, double averages) {
  if (!(averages > 1)) return INFINITY;
  const double g2 = (averages * std::min(1.0, std::max(0.0, coherence)) - 1.0) / (averages - 1.0);
  return random_error(g2, averages - 1.0);
}

FrequencyResponse estimate_frequency_response(const std::vector<double>& u, const std::vector<double>& y, double dt,
                                              const FrequencyResponseOptions& opt) {
  const size_t n = u.size();
  if (n != y.size()) throw Error("frequency response: input and output lengths differ");
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("frequency response: the sample step must be > 0");
  if (n < 64) throw Error("frequency response: " + std::to_string(n) + " samples, at least 64 are needed");
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(u[i]) || !std::isfinite(y[i])) {
      throw Error("frequency response: sample " + std::to_string(i) + " is not finite");
    }
  }
  if (!(opt.overlap >= 0 && opt.overlap < 1)) throw Error("frequency response: overlap must be in [0, 1)");
  if (opt.points_per_decade < 2) throw Error("frequency response: at least 2 points per decade");
  const double record_s = (double)n * dt;

  std::vector<double> windows = opt.windows_s;
  if (windows.empty()) {
    // CIFER practice: the longest window about half the record, five windows down to a sixth
    // of it (the manual's example uses 5..30 s).
    const double longest = record_s / 2, shortest = std::max(longest / 6, 32 * dt);
    if (shortest >= longest) {
      windows.push_back(longest);
    } else {
      for (int i = 0; i < 5; ++i) windows.push_back(longest * std::pow(shortest / longest, i / 4.0));
    }
  }
  std::sort(windows.begin(), windows.end(), std::greater<double>());
  std::vector<size_t> lens;
  for (double w : windows) {
    if (!(w > 0) || !std::isfinite(w)) throw Error("frequency response: window lengths must be > 0");
    const size_t len = (size_t)std::lround(w / dt);
    if (len < 16) throw Error("window " + fmt(w) + " s is shorter than 16 samples");
    if (len > n) throw Error("window " + fmt(w) + " s is longer than the " + fmt(record_s) + " s record");
    const size_t hop = std::max<size_t>(1, (size_t)std::lround((double)len * (1.0 - opt.overlap)));
    if ((n - len) / hop + 1 < 2) {
      throw Error("window " + fmt(w) + " s fits the " + fmt(record_s) +
                  " s record only once: coherence needs at least two averages");
    }
    lens.push_back(len);
  }

  FrequencyResponse fr;
  fr.dt_s = dt;
  fr.hold = opt.hold;
  const double w_lo = 2.0 * 2.0 * kPi / ((double)lens.front() * dt);
  const double w_hi = 0.5 * kPi / dt;  // half the Nyquist frequency
  if (!(w_hi > w_lo)) throw Error("frequency response: the record is too short for its sample rate");
  const int points = (int)std::ceil(std::log10(w_hi / w_lo) * opt.points_per_decade) + 1;
  for (int i = 0; i < points; ++i) fr.w_rad_s.push_back(w_lo * std::pow(w_hi / w_lo, (double)i / (points - 1)));

  const Edges edges = find_edges(u, y, dt);
  fr.trim_start = edges.start;
  fr.trim_end = edges.end;
  std::vector<WindowSpectra> all;
  for (size_t len : lens) {
    all.push_back(window_spectra(u, y, dt, len, opt.overlap, edges, fr.w_rad_s));
    fr.windows_s.push_back(all.back().length_s);
    fr.averages.push_back(all.back().averages);
  }

  const size_t g_count = fr.w_rad_s.size();
  fr.h.resize(g_count);
  fr.magnitude_db.resize(g_count);
  fr.phase_deg.resize(g_count);
  fr.coherence.resize(g_count);
  fr.random_error.resize(g_count);
  fr.gxx.resize(g_count);
  fr.gyy.resize(g_count);
  fr.window.resize(g_count);
  double prev_phase = 0;
  for (size_t g = 0; g < g_count; ++g) {
    // Random error of each window here (Bendat & Piersol, as CIFER weighs its windows);
    // weights (eps_min / eps_i)^4 favour the best one strongly while still smoothing between
    // windows of similar quality.
    std::vector<double> err(all.size(), INFINITY);
    double best = INFINITY;
    int best_i = 0;
    for (size_t i = 0; i < all.size(); ++i) {
      if (!all[i].valid[g]) continue;
      err[i] = random_error(coherence_of(all[i].gxx[g], all[i].gyy[g], all[i].gxy[g]), all[i].averages);
      if (err[i] < best) {
        best = err[i];
        best_i = (int)i;
      }
    }
    double wsum = 0, gxx = 0, gyy = 0, navg = 0;
    cd gxy = 0;
    for (size_t i = 0; i < all.size(); ++i) {
      if (!all[i].valid[g]) continue;
      double wgt;
      if (std::isfinite(best)) {
        wgt = std::isfinite(err[i]) ? std::pow((best + 1e-12) / (err[i] + 1e-12), 4) : 0.0;
      } else {
        wgt = 1.0;  // no window has any coherence here: plain average
      }
      wsum += wgt;
      gxx += wgt * all[i].gxx[g];
      gyy += wgt * all[i].gyy[g];
      gxy += wgt * all[i].gxy[g];
      navg += wgt * all[i].averages;
    }
    if (wsum > 0) {
      gxx /= wsum;
      gyy /= wsum;
      gxy /= wsum;
      navg /= wsum;
    }
    const double g2 = coherence_of(gxx, gyy, gxy);
    cd h = gxx > 0 ? gxy / gxx : cd(0, 0);
    if (opt.hold == InputHold::kZeroOrder) {
      // The held staircase the aircraft saw is the samples through exp(-jw dt/2) sinc(w dt/2).
      const double x = 0.5 * fr.w_rad_s[g] * dt;
      h /= std::exp(cd(0, -x)) * (std::sin(x) / x);
    }
    fr.h[g] = h;
    fr.gxx[g] = gxx;
    fr.gyy[g] = gyy;
    fr.coherence[g] = g2;
    fr.random_error[g] = random_error_few_averages(g2, navg);
    fr.window[g] = best_i;
    fr.magnitude_db[g] = 20.0 * std::log10(std::max(std::abs(h), 1e-20));
    double ph = std::arg(h) * 180.0 / kPi;
    // Unwrap against the last coherent point, so one noisy point cannot shift every later
    // phase by a turn.
    if (g > 0) ph += 360.0 * std::round((prev_phase - ph) / 360.0);
    fr.phase_deg[g] = ph;
    if (g == 0 || g2 >= 0.5) prev_phase = ph;
  }
  return fr;
}

}  // namespace sysid
