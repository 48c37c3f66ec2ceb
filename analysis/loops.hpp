#pragma once
// The loop structures of Section 2.4, built as state-space realisations.
#include "synthesis/state_space.hpp"

namespace hfc {

/// Closed inner loop  x' = (A + B F) x + B G r,  v = C x : reference to velocity.
StateSpace closed_inner_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                             const Eigen::MatrixXd& C, const Eigen::MatrixXd& F,
                             const Eigen::MatrixXd& G);

/// (1/s) * sys, realised as [A 0; C 0], [B; D], [0 I], 0. With the closed inner
/// loop this is G_in1 = (1/s) C1 (sI - (A1 + B1 F1))^-1 B1 G1 (Section 2.4.1.2):
/// reference to position. Square systems only.
StateSpace append_integrator(const StateSpace& sys);

/// The whole outer loop of Section 2.4 around the closed inner loop: states
/// [x; z] with z the integral of C x (position / heading), u = F x + G K_p (r - z).
/// Input r; outputs [z; u], so a reference step shows the tracked position and
/// the servo commands together.
StateSpace closed_outer_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                             const Eigen::MatrixXd& F, const Eigen::MatrixXd& G, const Eigen::VectorXd& K_p);

/// Negative-feedback closed loop  u = K (r - y):  r -> y, i.e. G K (I + G K)^-1.
StateSpace unity_feedback(const StateSpace& G, const Eigen::MatrixXd& K);

/// G22 = -(I + G k)^-1 G of eq. (2.20)-(2.21): the transfer seen by the gain
/// deviation Delta of eq. (2.19) around the nominal loop with gain K.
StateSpace deviation_loop_g22(const StateSpace& G, const Eigen::MatrixXd& K);

/// The whole loop of Section 2.4 broken at the plant input (the servo
/// commands u), everything else closed: with states [x; z] and the controller
/// u = F x - G K_p z, L_u(s) = -[F, -G K_p] (sI - [A 0; C 0])^-1 [B; 0], so
/// that I + L_u closed is closed_outer_loop's state matrix. m x m, D = 0.
StateSpace plant_input_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                            const Eigen::MatrixXd& F, const Eigen::MatrixXd& G, const Eigen::VectorXd& K_p);

/// The outer loop broken at its output (position / heading): L_z = G_in K_p.
StateSpace outer_output_loop(const StateSpace& G_in, const Eigen::VectorXd& K_p);

}  // namespace hfc
