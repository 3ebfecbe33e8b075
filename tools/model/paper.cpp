// SPDX-License-Identifier: BSD-3-Clause
#include "paper.h"

#include <cmath>
#include <cstdio>

namespace model {
namespace {

std::string num(double v, int precision = 4) {
  // One number with at most 17 significant digits: < 48 bytes.
  char buf[48];
  (void)std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  return buf;
}

const Eigen::DiagonalMatrix<double, 12> kStateFlip(
    (Eigen::Matrix<double, 12, 1>() << 1, -1, -1, 1, -1, -1, 1, -1, -1, 1, -1, -1).finished());
const Eigen::DiagonalMatrix<double, 4> kInputFlip(Eigen::Vector4d(1, 1, -1, -1));

std::string reason_for(const Params& p, const std::string& m, int i, int j, double paper, double ours) {
  const double g = p.gravity_m_s2;
  if (m == "A") {
    if (i == kW && j == kRoll) {
      return "the printed -9.81 belongs to row v only: w' has g cos(theta) cos(phi), whose phi slope "
             "at hover is 0 (NOTES slip 4)";
    }
    if ((i == kP && j == kQ) || (i == kQ && j == kP)) {
      const double inertia = i == kP ? p.ixx_kg_m2 : p.iyy_kg_m2;
      const double implied_table = std::fabs(paper) * inertia / p.rotor_inertia_kg_m2;
      const double implied_b = std::fabs(paper) * 0.081 / p.rotor_inertia_kg_m2;
      return "gyroscopic J Or / I: the residual Or = O1 - O2 + O3 - O4 is 0 at a balanced hover; "
             "|" +
             num(paper, 3) + "| implies Or = " + num(implied_table, 3) + " rad/s with the table's J and I, or " +
             num(implied_b, 3) +
             " rad/s with the I = 0.081 kg m^2 of the printed B, about one rotor's hover speed at the "
             "table's b (a residual that does not cancel)";
    }
    if (i <= kW && j == i) {
      const double k = i == kW ? p.drag_z_n_s_m : p.drag_xy_n_s_m;
      return "linear drag -k/m = -" + num(k, 3) + "/" + num(p.mass_kg, 3) +
             " (an extra of this model, switchable; the paper's model has no aerodynamic force)";
    }
    if (i >= kP && i <= kR && j == i) {
      return "rotational drag -k_rot/I (an extra of this model, switchable)";
    }
    if ((i == kU && j == kPitch) || (i == kV && j == kRoll)) {
      return "gravity term: ours is " + num(ours, 4) + " with g = " + num(g, 4);
    }
    if (i <= kR && j <= kR) return "coupling at a non-hover trim point (ours is linearized where you asked)";
    return "kinematics (x' = R v, Euler rates) at a non-level trim";
  }
  // B, in physical U1..U4.
  if (i == kW && j == 0) {
    return "1/m: the printed " + num(paper, 5) + " = 1/" + num(1 / paper, 4) + " kg, the table's mass is " +
           num(p.mass_kg, 4) + " kg (1/m = " + num(1 / p.mass_kg, 4) + ")";
  }
  if ((i == kP && j == 1) || (i == kQ && j == 2)) {
    const double inertia = i == kP ? p.ixx_kg_m2 : p.iyy_kg_m2;
    return "1/I: the printed " + num(paper, 6) + " = 1/" + num(1 / paper, 4) + " kg m^2, the table's " +
           (i == kP ? "Ixx" : "Iyy") + " is " + num(inertia, 4) + " kg m^2 (1/I = " + num(1 / inertia, 5) + ")";
  }
  if (i == kR && j == 3) {
    return "1/Izz: the printed " + num(paper, 5) + " = 1/" + num(1 / paper, 4) +
           " kg m^2 (numerically 100 J_TP), "
           "the table's Izz is " +
           num(p.izz_kg_m2, 4) + " kg m^2 (1/Izz = " + num(1 / p.izz_kg_m2, 5) + ")";
  }
  return "input coupling at a non-hover trim point";
}

}  // namespace

Eigen::MatrixXd paper_printed_a() {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(12, 12);
  a(0, 10) = 9.81;
  a(1, 9) = -9.81;
  a(2, 9) = -9.81;
  a(3, 4) = -1.63;
  a(4, 3) = 1.63;
  for (int i = 0; i < 6; ++i) a(6 + i, i) = 1;
  return a;
}

Eigen::MatrixXd paper_printed_b() {
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(12, 4);
  b(2, 0) = 0.7143;
  b(3, 1) = 12.3457;
  b(4, 2) = 12.3457;
  b(5, 3) = 7.0423;
  return b;
}

Eigen::MatrixXd to_paper_frame_a(const Eigen::MatrixXd& a) { return kStateFlip * a * kStateFlip; }

Eigen::MatrixXd to_paper_frame_b(const Eigen::MatrixXd& b) { return kStateFlip * b * kInputFlip; }

std::vector<EntryDiff> compare_with_paper(const Params& p, const Eigen::MatrixXd& a_pf, const Eigen::MatrixXd& b_pf) {
  const std::vector<std::string> states = state_labels();
  const std::vector<std::string> inputs = {"U1", "U2", "U3", "U4"};
  std::vector<EntryDiff> out;
  auto scan = [&](const std::string& name, const Eigen::MatrixXd& paper, const Eigen::MatrixXd& ours,
                  const std::vector<std::string>& cols) {
    for (int i = 0; i < paper.rows(); ++i) {
      for (int j = 0; j < paper.cols(); ++j) {
        const double pv = paper(i, j), ov = ours(i, j);
        if (std::fabs(ov - pv) > 1e-3 * std::max(1.0, std::fabs(pv))) {
          out.push_back(EntryDiff{name, i, j, states[i], cols[j], pv, ov, reason_for(p, name, i, j, pv, ov)});
        }
      }
    }
  };
  scan("A", paper_printed_a(), a_pf, states);
  scan("B", paper_printed_b(), b_pf, inputs);
  return out;
}

}  // namespace model
