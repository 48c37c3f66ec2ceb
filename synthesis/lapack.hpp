#pragma once
// Thin, checked wrappers over the few LAPACK routines hfc needs where Eigen has
// no equivalent (eigenvalue reordering) or where LAPACK is markedly faster.
#include <Eigen/Dense>

namespace hfc {

/// Real Schur form  M = U T U'  with the eigenvalues of T's leading block those
/// in the open left half plane (LAPACK dgees with SORT='S'). `stable_count` is
/// the dimension of that block, so U.leftCols(stable_count) spans the stable
/// invariant subspace of M.
struct OrderedSchur {
  Eigen::MatrixXd T, U;
  Eigen::VectorXcd eigenvalues;  // in the order of T's diagonal
  int stable_count = 0;
};
OrderedSchur ordered_real_schur(Eigen::MatrixXd M);  ///< M by value: pass an rvalue to spare a copy

/// Eigenvalues only (LAPACK dgeev without eigenvectors).
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& M);

/// Generalised eigenvalues of the pencil (P, Q): det(P - lambda Q) = 0, as the
/// pairs lambda_i = alpha_i / beta_i (LAPACK dggev, QZ). beta_i = 0 is an
/// infinite eigenvalue; alpha_i = beta_i = 0 (to rounding) marks a singular
/// pencil, which the caller must test for. Preconditions: P, Q square, same size.
struct GeneralisedEigenvalues {
  Eigen::VectorXcd alpha;
  Eigen::VectorXd beta;
};
GeneralisedEigenvalues generalised_eigenvalues(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Q);

}  // namespace hfc
