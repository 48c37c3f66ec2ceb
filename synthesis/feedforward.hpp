#pragma once
// The feedforward gain of the two-layer controller (Section 2.4). The outer-loop
// K_p is the engineer's choice in the spec; analysis/ judges it (tuning_margin.hpp).
#include <Eigen/Dense>

namespace hfc {

/// G = -(C (A + B F)^-1 B)^-1  (below eq. 2.15): gives the closed inner loop
/// x' = (A + B F) x + B G r unit DC gain from r to C x.
/// Preconditions: A + B F nonsingular, C (A + B F)^-1 B square and nonsingular;
/// a violation throws DesignError saying which.
Eigen::MatrixXd feedforward_gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                 const Eigen::MatrixXd& C, const Eigen::MatrixXd& F);

}  // namespace hfc
