#pragma once
// The small-gain box of the decentralised outer loop (eq. 2.19-2.23), computed
// onboard from the vehicle's own model at load time (outside the tick; it
// allocates): with K_p = k_c I + Delta, the loop stays stable for every diagonal
// Delta with ||Delta||_inf < 1 / ||G22||_inf, G22 = -(I + G_in k_c)^-1 G_in,
// G_in(s) = (1/s) C (sI - A - B F)^-1 B G. The design side computes the same
// box with analysis/tuning_margin.hpp (Bruinsma-Steinbuch); this is a second,
// deliberately simpler implementation (bisection on the Hamiltonian test),
// which tests/analysis/test_small_gain_box.cpp checks against it.
#include <Eigen/Dense>

namespace hfc::flight {

/// An upper bound, within about 1e-6 relative, of ||C (sI - A)^-1 B||_inf for a
/// Hurwitz A: bisection between a frequency-grid lower bound and a level at
/// which the Hamiltonian [A, B B'/g; -C'C/g, -A'] has no eigenvalue on the
/// imaginary axis (tolerance 1e-7 relative: a near-axis eigenvalue counts as on
/// it, which can only raise the bound). +infinity if A is not Hurwitz or no
/// level below 1e12 x the lower bound passes. Preconditions: sizes conform
/// (checked: +infinity otherwise).
double hinf_norm_upper_bound(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C);

struct SmallGainBox {
  bool nominal_stable = false;  ///< the loop closed with k_c I is Hurwitz (else the box does not apply)
  double g22_norm = 0;          ///< upper bound of ||G22||_inf (+inf when not stable)
  double radius = 0;            ///< 1 / g22_norm: the admissible ||Delta||_inf
};

/// The box around k_c I for the inner loop A + B F with feedforward G and position output C.
SmallGainBox small_gain_box(const Eigen::MatrixXd& A_cl, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                            const Eigen::MatrixXd& G, double k_c);

}  // namespace hfc::flight
