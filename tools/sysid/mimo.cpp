// SPDX-License-Identifier: BSD-3-Clause
// Frequency-response matrix from several inputs (CIFER MISOSA): the spectral matrix of inputs
// and outputs per window length, summed over records, conditioned by Gxx^-1 Gxy, windows
// combined per output by the random error of its conditioned elements (COMPOSITE).
#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Dense>
#include <unsupported/Eigen/FFT>

#include "sysid.h"
#include "sysid_common.h"

namespace sysid {
namespace {

using detail::cd;
using detail::fmt;
using detail::kPi;

double spread(const std::vector<double>& v, size_t a, size_t b) {
  double m = 0;
  for (size_t i = a; i < b; ++i) m += v[i];
  m /= (double)(b - a);
  double s = 0;
  for (size_t i = a; i < b; ++i) s += (v[i] - m) * (v[i] - m);
  return std::sqrt(s / (double)(b - a));
}

double mean(const std::vector<double>& v, size_t a, size_t b) {
  double m = 0;
  for (size_t i = a; i < b; ++i) m += v[i];
  return m / (double)(b - a);
}

// Spectral matrices of one window length at the grid frequencies, channels = inputs then
// outputs, summed over the segments of every record.
struct WindowMatrix {
  double length_s = 0, averages = 0, w_low_rad_s = 0, cell_rad_s = 0;
  std::vector<Eigen::MatrixXcd> s;  // per grid point
  std::vector<bool> valid;
};

WindowMatrix window_matrix(const MimoData& d, size_t len, double overlap, const std::vector<double>& grid) {
  const size_t nin = d.input_names.size(), nch = nin + d.output_names.size();
  const double dt = d.dt_s;
  WindowMatrix wm;
  wm.length_s = (double)len * dt;
  wm.w_low_rad_s = 2.0 * 2.0 * kPi / wm.length_s;
  wm.cell_rad_s = 2.0 * 2.0 * kPi / wm.length_s;  // Hann: about two bins wide
  const size_t hop = std::max<size_t>(1, (size_t)std::lround((double)len * (1.0 - overlap)));
  std::vector<double> win(len);
  double win_sq = 0;
  for (size_t i = 0; i < len; ++i) {
    win[i] = 0.5 - 0.5 * std::cos(2.0 * kPi * (double)i / (double)len);
    win_sq += win[i] * win[i];
  }
  const size_t nfft = 1;
  size_t nf = nfft;
  while (nf < 4 * len) nf <<= 1;
  const size_t half = nf / 2;
  // The bins the grid interpolates between.
  std::vector<size_t> k0(grid.size());
  std::vector<double> frac(grid.size());
  wm.valid.assign(grid.size(), false);
  for (size_t g = 0; g < grid.size(); ++g) {
    const double bin = grid[g] * (double)nf * dt / (2.0 * kPi);
    k0[g] = (size_t)std::floor(bin);
    frac[g] = bin - (double)k0[g];
    wm.valid[g] = grid[g] >= wm.w_low_rad_s * (1 - 1e-9) && k0[g] + 1 <= half;
  }
  wm.s.assign(grid.size(), Eigen::MatrixXcd::Zero((int)nch, (int)nch));
  Eigen::FFT<double> fft;
  std::vector<double> buf(nf);
  std::vector<cd> spec;
  std::vector<std::vector<cd>> x(nch);
  double w_data = 0, segments_total = 0, corr_weighted = 0;
  // Each input's largest spread over the records: an input that barely moves in a record
  // (the other axes' loops answering a sweep they hardly see) must not decide whether that
  // record starts in trim.
  std::vector<double> largest(nin, 0.0);
  for (const MimoRecord& r : d.records) {
    for (size_t c = 0; c < nin; ++c) largest[c] = std::max(largest[c], spread(r.inputs[c], 0, r.t_s.size()));
  }
  for (const MimoRecord& r : d.records) {
    const size_t n = r.t_s.size();
    if (n < len) continue;
    // A record that starts (ends) in trim, every input steady, is extended there with its trim
    // values so that every sample sits under the same number of windows (as fit does).
    const size_t edge = std::max<size_t>(2, std::min<size_t>(n / 4, (size_t)std::lround(0.5 / dt)));
    bool start = true, end = true;
    for (size_t c = 0; c < nin; ++c) {
      const std::vector<double>& u = r.inputs[c];
      const double whole = std::max(spread(u, 0, n), 0.01 * largest[c]);
      start = start && spread(u, 0, edge) <= 0.1 * whole + 1e-300;
      end = end && spread(u, n - edge, n) <= 0.1 * whole + 1e-300;
    }
    const size_t pad = len - hop, pad0 = start ? pad : 0, pad1 = end ? pad : 0;
    std::vector<std::vector<double>> ch(nch);
    for (size_t c = 0; c < nch; ++c) {
      const std::vector<double>& v = c < nin ? r.inputs[c] : r.outputs[c - nin];
      ch[c].assign(pad0, mean(v, 0, edge));
      ch[c].insert(ch[c].end(), v.begin(), v.end());
      ch[c].insert(ch[c].end(), pad1, mean(v, n - edge, n));
    }
    const size_t np = n + pad0 + pad1;
    const size_t segs = (np - len) / hop + 1;
    const size_t inside = (n - len) / hop + 1;
    double corr = 0;
    for (size_t j = 1; j < inside && j * hop < len; ++j) {
      double rr = 0;
      for (size_t i = 0; i + j * hop < len; ++i) rr += win[i] * win[i + j * hop];
      rr /= win_sq;
      corr += (1.0 - (double)j / (double)inside) * rr * rr;
    }
    segments_total += (double)inside;
    corr_weighted += (double)inside / (1.0 + 2.0 * corr);
    for (size_t sgi = 0; sgi < segs; ++sgi) {
      const size_t st = sgi * hop;
      for (size_t i = 0; i < len; ++i) {
        if (st + i >= pad0 && st + i < pad0 + n) w_data += win[i] * win[i];
      }
      for (size_t c = 0; c < nch; ++c) {
        const double m = mean(ch[c], st, st + len);
        std::fill(buf.begin(), buf.end(), 0.0);
        for (size_t i = 0; i < len; ++i) buf[i] = (ch[c][st + i] - m) * win[i];
        fft.fwd(spec, buf);
        x[c].resize(grid.size() * 2);
        for (size_t g = 0; g < grid.size(); ++g) {
          if (!wm.valid[g]) continue;
          x[c][2 * g] = spec[k0[g]];
          x[c][2 * g + 1] = spec[k0[g] + 1];
        }
      }
      for (size_t g = 0; g < grid.size(); ++g) {
        if (!wm.valid[g]) continue;
        for (int side = 0; side < 2; ++side) {
          const double f = side ? frac[g] : 1.0 - frac[g];
          for (size_t a = 0; a < nch; ++a) {
            const cd xa = std::conj(x[a][2 * g + side]);
            for (size_t b = 0; b < nch; ++b) wm.s[g](a, b) += f * xa * x[b][2 * g + side];
          }
        }
      }
    }
  }
  wm.averages = corr_weighted;
  const double scale = w_data > 0 ? 2.0 * dt / w_data / (2.0 * kPi) : 0.0;
  for (auto& m : wm.s) m *= scale;
  (void)segments_total;
  return wm;
}

// Partial coherences of each input with the last channel (the output) given the other inputs,
// from the inverse of the spectral matrix; false if the matrix is singular.
bool partial_coherences(const Eigen::MatrixXcd& s, std::vector<double>* g2) {
  const int n = (int)s.rows();
  Eigen::FullPivLU<Eigen::MatrixXcd> lu(s);
  if (lu.rank() < n) return false;
  const Eigen::MatrixXcd p = lu.inverse();
  g2->assign(n - 1, 0.0);
  for (int i = 0; i + 1 < n; ++i) {
    const double den = p(i, i).real() * p(n - 1, n - 1).real();
    (*g2)[i] = den > 0 ? std::min(1.0, std::norm(p(i, n - 1)) / den) : 0.0;
  }
  return true;
}

double unwrap_against(double ph, double prev) { return ph + 360.0 * std::round((prev - ph) / 360.0); }

}  // namespace

MimoData extract_mimo(const Table& table, const MimoRequest& req) {
  if (req.inputs.empty() || req.outputs.empty()) throw Error("mimo: at least one input and one output are needed");
  MimoData d;
  d.input_names = req.inputs;
  d.output_names = req.outputs;
  std::vector<std::pair<double, double>> wins = req.windows_s;
  const bool whole = wins.empty();
  if (whole) wins.push_back({0, 0});
  std::vector<double> in_spread(req.inputs.size(), 0.0), out_spread(req.outputs.size(), 0.0);
  for (const auto& w : wins) {
    MimoRecord r;
    auto column = [&](const std::string& name, bool is_input) {
      SegmentRequest sr;
      sr.input = name;
      sr.output = name;
      sr.time = req.time;
      sr.has_t0 = sr.has_t1 = !whole;
      sr.t0_s = w.first;
      sr.t1_s = w.second;
      sr.min_samples = req.min_samples;
      sr.require_excited_input = sr.require_varying_output = false;
      Segment seg = extract_segment(table, sr);
      (void)is_input;
      if (r.t_s.empty()) {
        r.t_s = seg.t_s;
        if (d.dt_s == 0) d.dt_s = seg.dt_s;
        if (std::fabs(seg.dt_s - d.dt_s) > 1e-3 * d.dt_s) {
          throw Error("the records have different sample steps (" + fmt(d.dt_s) + " and " + fmt(seg.dt_s) + " s)");
        }
        d.resampled = d.resampled || seg.resampled;
      }
      return seg.input;
    };
    for (const std::string& u : req.inputs) r.inputs.push_back(column(u, true));
    for (const std::string& y : req.outputs) r.outputs.push_back(column(y, false));
    for (size_t i = 0; i < r.inputs.size(); ++i) in_spread[i] += spread(r.inputs[i], 0, r.t_s.size());
    for (size_t i = 0; i < r.outputs.size(); ++i) out_spread[i] += spread(r.outputs[i], 0, r.t_s.size());
    d.records.push_back(std::move(r));
  }
  for (size_t i = 0; i < req.inputs.size(); ++i) {
    if (!(in_spread[i] > 0)) {
      throw Error("input '" + req.inputs[i] + "' is constant in every record: nothing excites the system through it");
    }
  }
  for (size_t i = 0; i < req.outputs.size(); ++i) {
    if (!(out_spread[i] > 0)) throw Error("output '" + req.outputs[i] + "' is constant in every record");
  }
  return d;
}

std::pair<double, double> MimoResponse::input_band(size_t input) const {
  const std::vector<double>& g = gxx[input];
  const double peak = *std::max_element(g.begin(), g.end());
  double lo = INFINITY, hi = 0;
  for (size_t k = 0; k < g.size(); ++k) {
    if (g[k] >= 1e-3 * peak && peak > 0) {
      lo = std::min(lo, w_rad_s[k]);
      hi = std::max(hi, w_rad_s[k]);
    }
  }
  return {lo, hi};
}

MimoResponse estimate_mimo_response(const MimoData& d, const FrequencyResponseOptions& opt) {
  const size_t nin = d.input_names.size(), nout = d.output_names.size();
  if (d.records.empty() || nin == 0 || nout == 0) throw Error("mimo: no data");
  if (!(d.dt_s > 0)) throw Error("mimo: the sample step must be > 0");
  if (!(opt.overlap >= 0 && opt.overlap < 1)) throw Error("mimo: overlap must be in [0, 1)");
  const double dt = d.dt_s;
  size_t shortest = SIZE_MAX, total = 0;
  for (const MimoRecord& r : d.records) {
    shortest = std::min(shortest, r.t_s.size());
    total += r.t_s.size();
  }
  std::vector<double> windows = opt.windows_s;
  if (windows.empty()) {
    // As fit: the longest window half a record (the shortest record), five down to a sixth.
    const double longest = (double)shortest * dt / 2, low = std::max(longest / 6, 32 * dt);
    if (low >= longest) {
      windows.push_back(longest);
    } else {
      for (int i = 0; i < 5; ++i) windows.push_back(longest * std::pow(low / longest, i / 4.0));
    }
  }
  std::sort(windows.begin(), windows.end(), std::greater<double>());
  std::vector<size_t> lens;
  for (double w : windows) {
    const size_t len = (size_t)std::lround(w / dt);
    if (!(w > 0) || len < 16) throw Error("window " + fmt(w) + " s is shorter than 16 samples");
    if (len > shortest) {
      throw Error("window " + fmt(w) + " s is longer than the shortest record (" + fmt((double)shortest * dt) + " s)");
    }
    lens.push_back(len);
  }
  (void)total;
  MimoResponse fr;
  fr.input_names = d.input_names;
  fr.output_names = d.output_names;
  fr.dt_s = dt;
  fr.hold = opt.hold;
  const double w_lo = 2.0 * 2.0 * kPi / ((double)lens.front() * dt), w_hi = 0.5 * kPi / dt;
  if (!(w_hi > w_lo)) throw Error("mimo: the records are too short for their sample rate");
  const int points = (int)std::ceil(std::log10(w_hi / w_lo) * opt.points_per_decade) + 1;
  for (int i = 0; i < points; ++i) fr.w_rad_s.push_back(w_lo * std::pow(w_hi / w_lo, (double)i / (points - 1)));
  const size_t ng = fr.w_rad_s.size();

  std::vector<WindowMatrix> all;
  for (size_t len : lens) {
    all.push_back(window_matrix(d, len, opt.overlap, fr.w_rad_s));
    if (!(all.back().averages >= 2)) {
      throw Error("window " + fmt(all.back().length_s) +
                  " s fits the records fewer than two times: coherence needs averages");
    }
    fr.windows_s.push_back(all.back().length_s);
    fr.averages.push_back(all.back().averages);
  }

  fr.elements.assign(nin * nout, MimoElement());
  for (auto& e : fr.elements) {
    e.h.assign(ng, 0.0);
    e.h_single.assign(ng, 0.0);
    e.magnitude_db.assign(ng, -400.0);
    e.phase_deg.assign(ng, 0.0);
    e.coherence.assign(ng, 0.0);
    e.coherence_single.assign(ng, 0.0);
    e.random_error.assign(ng, INFINITY);
    e.points_per_cell.assign(ng, 1.0);
  }
  fr.multiple_coherence.assign(nout, std::vector<double>(ng, 0.0));
  fr.points_per_cell.assign(nout, std::vector<double>(ng, 1.0));
  fr.gxx.assign(nin, std::vector<double>(ng, 0.0));
  const double grid_step = std::pow(w_hi / w_lo, 1.0 / (points - 1)) - 1.0;  // relative spacing
  const double cond_loss = (double)nin - 1.0;                                // averages spent on the other inputs

  std::vector<int> idx(nin + 1);
  for (size_t j = 0; j < nout; ++j) {
    for (size_t i = 0; i < nin; ++i) idx[i] = (int)i;
    idx[nin] = (int)(nin + j);
    std::vector<double> prev_phase(nin, 0.0);
    for (size_t g = 0; g < ng; ++g) {
      // Each window's partial coherences and conditioned random errors for this output.
      std::vector<std::vector<double>> err(all.size(), std::vector<double>(nin, INFINITY));
      std::vector<Eigen::MatrixXcd> sub(all.size());
      for (size_t w = 0; w < all.size(); ++w) {
        if (!all[w].valid[g]) continue;
        sub[w].resize(nin + 1, nin + 1);
        for (size_t a = 0; a <= nin; ++a)
          for (size_t b = 0; b <= nin; ++b) sub[w](a, b) = all[w].s[g](idx[a], idx[b]);
        std::vector<double> g2;
        if (!partial_coherences(sub[w], &g2)) {
          sub[w].resize(0, 0);
          continue;
        }
        for (size_t i = 0; i < nin; ++i) err[w][i] = random_error_few_averages(g2[i], all[w].averages - cond_loss);
      }
      // COMPOSITE per element: the windows' spectral matrices weighted (eps_min / eps)^4 by that
      // element's own random error, as fit does. (One choice per output, e.g. by the RMS over
      // the inputs, lets an input the output does not respond to - every window at its
      // capped error - average the short windows in everywhere, whose leakage biases the low
      // frequencies of the element that matters.) Index nin: the RMS over the inputs, for the
      // figures of the output as a whole (multiple coherence, autospectra).
      for (size_t i = 0; i <= nin; ++i) {
        std::vector<double> e(all.size(), INFINITY);
        double best = INFINITY;
        size_t best_w = 0;
        for (size_t w = 0; w < all.size(); ++w) {
          if (sub[w].size() == 0) continue;
          if (i < nin) {
            e[w] = std::min(10.0, err[w][i]);
          } else {
            double ss = 0;
            for (size_t q = 0; q < nin; ++q) ss += std::pow(std::min(10.0, err[w][q]), 2);
            e[w] = std::sqrt(ss / (double)nin);
          }
          if (e[w] < best) {
            best = e[w];
            best_w = w;
          }
        }
        Eigen::MatrixXcd s = Eigen::MatrixXcd::Zero(nin + 1, nin + 1);
        double wsum = 0, navg = 0;
        for (size_t w = 0; w < all.size(); ++w) {
          if (sub[w].size() == 0) continue;
          const double wgt = std::isfinite(best) ? std::pow((best + 1e-12) / (e[w] + 1e-12), 4) : 1.0;
          s += wgt * sub[w];
          navg += wgt * all[w].averages;
          wsum += wgt;
        }
        if (!(wsum > 0)) continue;
        s /= wsum;
        navg /= wsum;
        const double cells = std::max(1.0, all[best_w].cell_rad_s / (grid_step * fr.w_rad_s[g]));
        const Eigen::MatrixXcd gxx = s.topLeftCorner(nin, nin);
        const Eigen::VectorXcd gxy = s.topRightCorner(nin, 1);
        const double gyy = s(nin, nin).real();
        Eigen::FullPivLU<Eigen::MatrixXcd> lu(gxx);
        std::vector<double> g2;
        if (lu.rank() < (int)nin || !partial_coherences(s, &g2)) continue;
        const Eigen::VectorXcd h = lu.solve(gxy);
        if (i == nin) {
          fr.points_per_cell[j][g] = cells;
          if (j == 0) {
            for (size_t q = 0; q < nin; ++q) fr.gxx[q][g] = gxx(q, q).real();
          }
          const cd explained = (gxy.adjoint() * h)(0);
          fr.multiple_coherence[j][g] = gyy > 0 ? std::min(1.0, std::max(0.0, explained.real() / gyy)) : 0.0;
          continue;
        }
        cd hold = 1.0;
        if (opt.hold == InputHold::kZeroOrder) {
          const double x = 0.5 * fr.w_rad_s[g] * dt;
          hold = std::exp(cd(0, -x)) * (std::sin(x) / x);
        }
        MimoElement& el = fr.elements[j * nin + i];
        el.h[g] = h(i) / hold;
        const double gii = gxx(i, i).real();
        el.h_single[g] = gii > 0 ? gxy(i) / gii / hold : cd(0, 0);
        el.coherence_single[g] = gii > 0 && gyy > 0 ? std::min(1.0, std::norm(gxy(i)) / (gii * gyy)) : 0.0;
        el.coherence[g] = g2[i];
        el.random_error[g] = random_error_few_averages(g2[i], navg - cond_loss);
        el.points_per_cell[g] = cells;
        el.magnitude_db[g] = 20.0 * std::log10(std::max(std::abs(el.h[g]), 1e-20));
        double ph = std::arg(el.h[g]) * 180.0 / kPi;
        if (g > 0) ph = unwrap_against(ph, prev_phase[i]);
        el.phase_deg[g] = ph;
        if (g == 0 || g2[i] >= 0.5) prev_phase[i] = ph;
      }
    }
  }
  return fr;
}

FrequencyResponse element_response(const MimoResponse& m, size_t output, size_t input) {
  const MimoElement& e = m.at(output, input);
  FrequencyResponse fr;
  fr.w_rad_s = m.w_rad_s;
  fr.h = e.h;
  fr.magnitude_db = e.magnitude_db;
  fr.phase_deg = e.phase_deg;
  fr.coherence = e.coherence;
  fr.random_error = e.random_error;
  fr.gxx = m.gxx[input];
  fr.gyy.assign(m.w_rad_s.size(), 0.0);
  fr.window.assign(m.w_rad_s.size(), 0);
  fr.windows_s = m.windows_s;
  fr.averages = m.averages;
  fr.dt_s = m.dt_s;
  fr.hold = m.hold;
  return fr;
}

}  // namespace sysid
