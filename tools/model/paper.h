// SPDX-License-Identifier: BSD-3-Clause
// paper.h - the paper's printed A and B (Eq. "Eqn.AB") and the side-by-side comparison.
//
// Frame: the paper's Eq. (1) is written in a z-up body frame (x forward, y left, z up, as
// Bresciani's): +U1/m and -g cos(theta) cos(phi) on w', +g sin(theta) on u', -g cos(theta)
// sin(phi) on v'. Its printed A has exactly those gravity signs (+9.81 at (u, theta), -9.81 at
// (v, phi)). Our model is z down (quad_types.h). A z-up body frame is ours rotated 180 deg about
// x, so v, w, q, r, y, z, theta, psi change sign and u, p, x, phi do not; its torques U3, U4
// (about y left and z up) are minus ours. This file is the one place that converts:
//   A_paper = S A S,  B_paper = S B S_u,  S = diag(1,-1,-1, 1,-1,-1, 1,-1,-1, 1,-1,-1),
//   S_u = diag(1, 1, -1, -1),
// with B taken with respect to the physical U1 (N) and U2..U4 (N m) of Eq. (2).
// The state order is the paper's real one, [u v w p q r x y z phi theta psi] (rows 7-12 of its
// A integrate rows 1-6); the state vector printed beside it, [X Y Z U V W phi theta psi P Q R],
// does not match its own matrix.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "linear.h"

namespace model {

Eigen::MatrixXd paper_printed_a();  // 12 x 12, as printed
Eigen::MatrixXd paper_printed_b();  // 12 x 4, as printed

// The frame change above, applied to our A and B (B w.r.t. physical U1..U4).
Eigen::MatrixXd to_paper_frame_a(const Eigen::MatrixXd& a);
Eigen::MatrixXd to_paper_frame_b(const Eigen::MatrixXd& b);

struct EntryDiff {
  std::string matrix;  // "A" or "B"
  int row, col;        // 0-based
  std::string row_label, col_label;
  double paper, ours;  // ours in the paper's frame
  std::string reason;
};

// Every entry where |ours - paper| > 1e-3 * max(1, |paper|) (the paper prints four decimals),
// with the reason.
std::vector<EntryDiff> compare_with_paper(const Params& p, const Eigen::MatrixXd& a_paper_frame,
                                          const Eigen::MatrixXd& b_paper_frame);

}  // namespace model
