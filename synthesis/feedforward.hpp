#pragma once
// Feedforward and outer-loop gains of the two-layer controller (Section 2.4).
#include <Eigen/Dense>

namespace hfc {

/// G = -(C (A + B F)^-1 B)^-1  (below eq. 2.15): gives the closed inner loop
/// x' = (A + B F) x + B G r unit DC gain from r to C x.
/// Preconditions: A + B F nonsingular, C (A + B F)^-1 B square and nonsingular;
/// a violation throws DesignError saying which.
Eigen::MatrixXd feedforward_gain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                 const Eigen::MatrixXd& C, const Eigen::MatrixXd& F);

/// Decentralised proportional outer-loop gain, eq. (2.19):
/// K_p = k_p I + Delta with Delta diagonal. Returns diag(k_p + deviations).
Eigen::MatrixXd decentralised_p_gain(double k_p, const Eigen::VectorXd& deviations);

}  // namespace hfc
