#pragma once
// Eigenvalues of a real Hamiltonian matrix M = [A G; Q -A'] (G = G', Q = Q')
// by Van Loan's square-reduced method: N = M^2 is skew-Hamiltonian, an
// orthogonal symplectic similarity (the Paige-Van Loan reduction) brings it to
// [W X; 0 W'] with W upper Hessenberg, and the eigenvalues of M are
// +-sqrt(lambda(W)). It solves one n x n Hessenberg eigenvalue problem instead
// of a general 2n x 2n one (about a third of the work of dgeev on M) and keeps
// the +-lambda pairing exact. The price is accuracy for eigenvalues small
// against ||M|| (an eigenvalue mu of W carries an error ~ eps ||M||^2, so
// sqrt(mu) ~ eps ||M||^2 / |lambda|); a simple real mu stays real, so a
// simple imaginary eigenvalue of M is never lost to rounding.
#include <Eigen/Dense>

namespace hfc {

/// The orthogonal symplectic reduction of a skew-Hamiltonian N = [A G; Q A']
/// (G = -G', Q = -Q'): U' N U = [W X; 0 W'], W upper Hessenberg. Returns W;
/// `residual_q`, if given, receives max |entry| of the reduced lower-left block
/// before it is dropped (zero in exact arithmetic; a test hook).
/// Precondition: N is 2n x 2n.
Eigen::MatrixXd skew_hamiltonian_hessenberg(Eigen::MatrixXd N, double* residual_q = nullptr);

/// The eigenvalues mu_i of W for N = M^2, i.e. the squares of M's eigenvalues,
/// one per +-pair (LAPACK dhseqr on W). An imaginary pair +-j w of M gives the
/// real mu = -w^2.
Eigen::VectorXcd hamiltonian_squared_eigenvalues(const Eigen::MatrixXd& M);

}  // namespace hfc
