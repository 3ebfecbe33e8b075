// SPDX-License-Identifier: BSD-3-Clause
// Multi-input frequency responses (MISOSA) and the state-space fit (DERIVID) on logs of a
// coupled craft flown by quad-model's 6-DOF model (mimo_synth.h): the conditioned responses
// against the truth where the plain single-input ones are biased, the derivatives within their
// Cramer-Rao bounds over seeds, undeterminable parameters named, doublet validation, and the
// structure reader's refusals.
#include <gtest/gtest.h>

#include <cmath>

#include "mimo_synth.h"
#include "sysid.h"

namespace {

using cd = std::complex<double>;

sysid::MimoResponse response(const mimo_synth::Log& log) {
  sysid::FrequencyResponseOptions o;
  o.points_per_decade = 30;
  return sysid::estimate_mimo_response(mimo_synth::data(log), o);
}

struct Errors {
  double mag_db = 0, phase_deg = 0;            // mean |error|
  double bias_mag_db = 0, bias_phase_deg = 0;  // mean signed error
  int n = 0;
};

// Errors against the truth over the input's band where the partial coherence >= 0.6.
Errors errors(const sysid::MimoResponse& fr, const sysid::StateSpaceStructure& truth, size_t o, size_t i, bool single) {
  Errors e;
  const auto band = fr.input_band(i);
  for (size_t g = 0; g < fr.w_rad_s.size(); ++g) {
    const double w = fr.w_rad_s[g];
    if (w < band.first || w > band.second || fr.at(o, i).coherence[g] < 0.6) continue;
    const cd t = sysid::state_space_response(truth, truth.values(), w)[o * fr.inputs() + i];
    const cd h = single ? fr.at(o, i).h_single[g] : fr.at(o, i).h[g];
    const cd r = std::log(h / t);
    e.mag_db += std::fabs(8.685889638 * r.real());
    e.phase_deg += std::fabs(57.29578 * r.imag());
    e.bias_mag_db += 8.685889638 * r.real();
    e.bias_phase_deg += 57.29578 * r.imag();
    ++e.n;
  }
  if (e.n) {
    e.mag_db /= e.n;
    e.phase_deg /= e.n;
    e.bias_mag_db /= e.n;
    e.bias_phase_deg /= e.n;
  }
  return e;
}

TEST(Mimo, ConditioningRecoversTheDirectResponsesWhereSingleInputIsBiased) {
  const sysid::StateSpaceStructure truth = mimo_synth::truth();
  const sysid::MimoResponse fr = response(mimo_synth::fly(1));
  // p / roll torque and q / pitch torque: through the misaligned IMU and the attitude loop the
  // pitch (roll) input follows the roll (pitch) sweep, and the craft answers both, so
  // G_iy / G_ii also holds the other input's contribution: a phase bias all along the band.
  for (size_t axis = 0; axis < 2; ++axis) {
    const Errors cond = errors(fr, truth, axis, axis, false);
    const Errors single = errors(fr, truth, axis, axis, true);
    std::printf(
        "%s: conditioned %.3f dB %.2f deg (bias %+.3f dB %+.2f deg), single-input %.3f dB %.2f deg "
        "(bias %+.3f dB %+.2f deg), %d points\n",
        axis ? "q/pitch" : "p/roll", cond.mag_db, cond.phase_deg, cond.bias_mag_db, cond.bias_phase_deg, single.mag_db,
        single.phase_deg, single.bias_mag_db, single.bias_phase_deg, cond.n);
    ASSERT_GE(cond.n, 30);
    EXPECT_LT(cond.mag_db, 0.5);
    EXPECT_LT(cond.phase_deg, 2.5);
    EXPECT_LT(std::fabs(cond.bias_phase_deg), 1.5);
    EXPECT_GT(std::fabs(single.bias_phase_deg), 4.0);
    EXPECT_GT(single.phase_deg, 2.0 * cond.phase_deg);
  }
  // The off-axis elements, the coupling itself: conditioned near the truth, the plain
  // single-input estimate of p / pitch torque far from it (the roll loop's share in it).
  for (size_t o = 0; o < 2; ++o) {
    const Errors cond = errors(fr, truth, o, 1 - o, false);
    const Errors single = errors(fr, truth, o, 1 - o, true);
    std::printf("%s: conditioned %.3f dB %.2f deg, single-input %.3f dB %.2f deg (%d points)\n",
                o ? "q/roll" : "p/pitch", cond.mag_db, cond.phase_deg, single.mag_db, single.phase_deg, cond.n);
    ASSERT_GE(cond.n, 20);
    EXPECT_LT(cond.mag_db, 1.0);
    EXPECT_LT(cond.phase_deg, 6.0);
    EXPECT_GT(single.mag_db + 0.1 * single.phase_deg, 3.0 * (cond.mag_db + 0.1 * cond.phase_deg));
  }
  // The yaw axis has no coupling: there both agree.
  const Errors cond = errors(fr, truth, 2, 2, false), single = errors(fr, truth, 2, 2, true);
  EXPECT_LT(cond.mag_db, 0.5);
  EXPECT_LT(single.mag_db, 0.5);
  // Multiple coherence of p with all inputs is high in the roll band.
  int high = 0, n = 0;
  const auto band = fr.input_band(0);
  for (size_t g = 0; g < fr.w_rad_s.size(); ++g) {
    if (fr.w_rad_s[g] < band.first || fr.w_rad_s[g] > band.second) continue;
    high += fr.multiple_coherence[0][g] >= 0.8;
    ++n;
  }
  EXPECT_GT(high, n / 2);
}

TEST(Mimo, ARecordsPlaceInTheLogDoesNotChangeItsResponse) {
  // Regression: whether a record starts in trim was decided from every input's spread in that
  // record alone, so the barely moving off-axis inputs of the yaw sweep (the roll and pitch
  // loops answering leftovers of the sweeps before) made it "not in trim" when it came last,
  // and its low frequencies read 29 deg late. Flown first or last, the response is the same.
  const sysid::StateSpaceStructure truth = mimo_synth::truth();
  const mimo_synth::Noise quiet{0.002, 0.0004};
  const sysid::MimoResponse last = response(mimo_synth::fly(5, false, quiet));
  const sysid::MimoResponse first =
      response(mimo_synth::fly(5, false, quiet, 75.0, mimo_synth::kMisalignDeg, mimo_synth::Amplitude(), {2, 1, 0}));
  for (const sysid::MimoResponse* fr : {&last, &first}) {
    const Errors e = errors(*fr, truth, 2, 2, false);
    std::printf("r/yaw flown %s: %.3f dB %.2f deg\n", fr == &last ? "last" : "first", e.mag_db, e.phase_deg);
    EXPECT_LT(e.mag_db, 0.3);
    EXPECT_LT(e.phase_deg, 2.0);
  }
}

TEST(Mimo, RandomErrorMatchesTheScatterOverSeeds) {
  // The conditioned random error the tool reports against the scatter of |H| over seeds.
  const sysid::StateSpaceStructure truth = mimo_synth::truth();
  const int seeds = 6;
  std::vector<sysid::MimoResponse> frs;
  for (int s = 0; s < seeds; ++s) frs.push_back(response(mimo_synth::fly(100 + s)));
  double ratio_sum = 0;
  int n = 0;
  const auto band = frs[0].input_band(0);
  for (size_t g = 0; g < frs[0].w_rad_s.size(); ++g) {
    const double w = frs[0].w_rad_s[g];
    if (w < band.first || w > band.second) continue;
    const cd t = sysid::state_space_response(truth, truth.values(), w)[0];
    double scatter = 0, reported = 0;
    for (const auto& fr : frs) {
      scatter += std::pow(std::log(std::abs(fr.at(0, 0).h[g] / t)), 2);
      reported += std::pow(fr.at(0, 0).random_error[g], 2);
    }
    if (!std::isfinite(reported)) continue;
    ratio_sum += std::sqrt(scatter / reported);
    ++n;
  }
  const double ratio = ratio_sum / n;
  std::printf("scatter / reported random error: %.2f over %d frequencies\n", ratio, n);
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(ratio, 2.0);
}

sysid::StateSpaceFit fit(const mimo_synth::Log& log, const sysid::StateSpaceStructure& start) {
  return sysid::fit_state_space(response(log), start);
}

// The structure the fit starts from: quad-model's hover linearization (no coupling, no delay).
sysid::StateSpaceStructure start() { return sysid::hover_structure(mimo_synth::params()); }

TEST(StateSpace, RecoversTheDerivativesWithinTheirCramerRaoBoundsOverSeeds) {
  // Every free parameter of the default hover structure over several noise seeds: direct and
  // coupling derivatives, the delays, and Lq, Mp whose truth is 0 on this craft.
  const sysid::StateSpaceStructure truth = mimo_synth::truth();
  const std::vector<double> th = truth.values();
  const int seeds = 5;  // 65 estimates; kept small for CI under ASan (2 cores)
  int within_2cr = 0, total = 0;
  double z2 = 0;
  for (int s = 0; s < seeds; ++s) {
    const sysid::StateSpaceFit f = fit(mimo_synth::fly(200 + s), start());
    ASSERT_FALSE(f.refused) << f.refusal;
    EXPECT_LT(f.cost_ave, 50);
    for (size_t p = 0; p < f.parameters.size(); ++p) {
      const sysid::Parameter& par = f.parameters[p];
      if (par.fixed) continue;
      const double z = (par.value - th[p]) / par.cr_bound;
      if (s == 0) {
        std::printf("%-12s truth %10.4f fit %10.4f CR %8.4f z %+.2f\n", par.name.c_str(), th[p], par.value,
                    par.cr_bound, z);
      }
      // Bounds that are not vacuous: every nonzero derivative and delay is determined.
      if (std::fabs(th[p]) > 1e-9) {
        EXPECT_LT(par.cr_bound, 0.2 * std::fabs(th[p])) << par.name;
      }
      within_2cr += std::fabs(z) <= 2;
      z2 += z * z;
      ++total;
    }
    // Only the zero couplings are named for the user to drop.
    for (const std::string& u : f.undetermined) {
      std::printf("seed %d undetermined: %s\n", 200 + s, u.c_str());
      EXPECT_TRUE(u.rfind("Lq ", 0) == 0 || u.rfind("Mp ", 0) == 0) << u;
    }
  }
  const double rms_z = std::sqrt(z2 / total);
  std::printf("%d of %d estimates within 2 CR, rms (estimate - truth) / CR = %.2f\n", within_2cr, total, rms_z);
  // Bounds that hold (about 95 % within two for a Gaussian) and are not vacuous (the scatter
  // fills them: rms z well above 0).
  EXPECT_GE(within_2cr, 0.8 * total);
  EXPECT_GT(rms_z, 0.4);
  EXPECT_LT(rms_z, 1.6);
}

TEST(StateSpace, NamesTheParametersThatTheDataCannotDetermine) {
  // An IMU mounted straight: no coupling, Lq, Mp, L_delta_lon, M_delta_lat are zero and
  // nothing excites them, so the fit names them for the user to fix or drop; the direct
  // derivatives and delays beside them are well determined and are not named.
  const sysid::StateSpaceFit f = fit(mimo_synth::fly(7, false, mimo_synth::Noise(), 75.0, 0.0), start());
  ASSERT_FALSE(f.refused);
  for (const std::string& u : f.undetermined) std::printf("undetermined: %s\n", u.c_str());
  auto named = [&](const std::string& n) {
    for (const std::string& u : f.undetermined)
      if (u.rfind(n + " ", 0) == 0) return true;
    return false;
  };
  for (const char* n : {"Lq", "Mp", "L_delta_lon", "M_delta_lat"}) EXPECT_TRUE(named(n)) << n;
  for (const char* n :
       {"Lp", "Mq", "Nr", "L_delta_lat", "M_delta_lon", "N_delta_ped", "tau_lat", "tau_lon", "tau_ped"}) {
    EXPECT_FALSE(named(n)) << n;
  }
  // The same craft with the misaligned IMU: the couplings L_delta_lon, M_delta_lat are excited
  // and no longer named.
  const sysid::StateSpaceFit g = fit(mimo_synth::fly(7), start());
  for (const std::string& u : g.undetermined) {
    EXPECT_TRUE(u.rfind("Lq ", 0) == 0 || u.rfind("Mp ", 0) == 0) << u;
  }
}

TEST(StateSpace, ValidatesOnDoubletsOfEveryAxis) {
  // The identified model simulated on doublets of every axis (the inputs as logged, one record
  // per axis) against the measured outputs. The doublets are sized so that the excited rate
  // stands well above the 0.02 rad/s noise (an earlier version used the sweeps' 0.004 N m,
  // whose response was about twice the noise, so any model's error was the noise itself).
  const sysid::StateSpaceStructure truth = mimo_synth::truth();
  const sysid::StateSpaceStructure model = start();
  const sysid::StateSpaceFit f = fit(mimo_synth::fly(3), model);
  ASSERT_FALSE(f.refused);
  const mimo_synth::Log d = mimo_synth::fly(4, true);
  const sysid::MimoData data = mimo_synth::data(d);
  const double noise = mimo_synth::Noise().rate_rad_s;
  for (size_t r = 0; r < data.records.size(); ++r) {
    const std::vector<sysid::Validation> v = sysid::validate_state_space(f.model, data.records[r], data.dt_s);
    const std::vector<sysid::Validation> v0 = sysid::validate_state_space(model, data.records[r], data.dt_s);
    const std::vector<sysid::Validation> vt = sysid::validate_state_space(truth, data.records[r], data.dt_s);
    std::printf(
        "record %zu rate: identified theil %.3f rms %.4f, truth rms %.4f, uncoupled start rms %.4f "
        "(peak %.3f)\n",
        r, v[r].theil, v[r].rms_error, vt[r].rms_error, v0[r].rms_error, v[r].measured_peak);
    // The excited axis' rate: the identified model follows it to within the noise, as the
    // truth does; the uncoupled start (the model's own linearization) does markedly worse on
    // the coupled axes (its error beyond the noise is about five times the identified one's).
    EXPECT_GT(v[r].measured_peak, 10 * noise);
    EXPECT_LT(v[r].theil, 0.1) << "record " << r;
    EXPECT_LT(v[r].rms_error, 1.2 * noise) << "record " << r;
    EXPECT_LT(v[r].rms_error, 1.1 * vt[r].rms_error) << "record " << r;
    if (r < 2) {
      EXPECT_GT(v0[r].rms_error, 1.5 * v[r].rms_error) << "record " << r;
    }
    // The off-axis rate of roll and pitch: the coupling the identified model holds.
    if (r < 2) {
      const size_t o = 1 - r;
      std::printf("  off-axis output %zu: identified rms %.4f, start rms %.4f\n", o, v[o].rms_error, v0[o].rms_error);
      EXPECT_LT(v[o].rms_error, 1.2 * noise);
      EXPECT_GT(v0[o].rms_error, 2 * v[o].rms_error);
    }
  }
}

TEST(StateSpace, StructureReaderRefusesWhatItCannotUse) {
  const nlohmann::json good = sysid::to_json(start());
  EXPECT_NO_THROW(sysid::structure_from_json(good));
  auto refuses = [&](nlohmann::json j, const std::string& part) {
    try {
      sysid::structure_from_json(j);
      ADD_FAILURE() << "accepted: " << part;
    } catch (const sysid::Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  nlohmann::json j = good;
  j["A"][0][0] = "Lx";
  refuses(j, "names 'Lx', which is not in \"parameters\"");
  j = good;
  j["B"].erase(0);
  refuses(j, "one row per state");
  j = good;
  j["outputs"] = {"p", "beta"};
  refuses(j, "output 'beta' is not one of the states");
  j = good;
  j["delays"][0] = -0.1;
  refuses(j, "delay of roll_torque_n_m");
  j = good;
  j["extra"] = 1;
  refuses(j, "unknown key \"extra\"");
  j = good;
  j["parameters"]["unused"] = 1.0;
  refuses(j, "'unused' appears in neither");
  j = good;
  j["parameters"]["Lp"] = "x";
  refuses(j, "parameter Lp must be a number");
}

TEST(StateSpace, RefusesWhenNoPairIsCoherent) {
  mimo_synth::Log log = mimo_synth::fly(9);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  for (auto& y : log.y)
    for (double& v : y) v = n(rng);  // outputs unrelated to the inputs
  const sysid::StateSpaceFit f = fit(log, start());
  EXPECT_TRUE(f.refused);
}

TEST(StateSpace, SimulationMatchesTheFrequencyResponse) {
  // A sinusoid through simulate_state_space settles to |T| and arg T of state_space_response.
  const sysid::StateSpaceStructure s = mimo_synth::truth();
  const double w = 3.0, dt = 0.01;
  std::vector<std::vector<double>> u(3, std::vector<double>(3000, 0.0));
  for (size_t k = 0; k < 3000; ++k) u[1][k] = std::sin(w * k * dt);
  // The held samples lag by half a step and are sinc-filtered: compare against that.
  const cd hold = std::exp(cd(0, -w * dt / 2)) * std::sin(w * dt / 2) / (w * dt / 2);
  const std::vector<std::vector<double>> y = sysid::simulate_state_space(s, u, dt);
  const cd t = sysid::state_space_response(s, s.values(), w)[0 * 3 + 1] * hold;  // p / pitch torque
  // Least-squares sinusoid fit over the last 10 s (the loop-free craft drifts: remove a ramp).
  Eigen::MatrixXd a(1000, 4);
  Eigen::VectorXd b(1000);
  for (int k = 0; k < 1000; ++k) {
    const double tk = (2000 + k) * dt;
    a.row(k) << std::sin(w * tk), std::cos(w * tk), 1.0, tk;
    b(k) = y[0][2000 + k];
  }
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b);
  const cd est(c(0), c(1));  // y = Re(T e^{jwt}) / j... as sin: a sin + b cos = Im(T e^{jwt})
  EXPECT_NEAR(std::abs(est), std::abs(t), 0.01 * std::abs(t));
  EXPECT_NEAR(std::arg(est), std::arg(t), 0.01);
}

}  // namespace
