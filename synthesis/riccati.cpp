#include "synthesis/riccati.hpp"

#include <cmath>

#include "synthesis/lapack.hpp"
#include "synthesis/state_space.hpp"

namespace hfc {

double are_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& S,
                             const Eigen::MatrixXd& Q, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd AtP = A.transpose() * P;
  const Eigen::MatrixXd PSP = P * (S * P);
  double scale, r;
  if (P == P.transpose()) {  // every solution hfc returns: P A = (A'P)', one product fewer
    scale = 2 * AtP.norm() + Q.norm() + PSP.norm();
    r = (AtP + AtP.transpose() + Q - PSP).norm();
  } else {
    const Eigen::MatrixXd PA = P * A;
    scale = AtP.norm() + PA.norm() + Q.norm() + PSP.norm();
    r = (AtP + PA + Q - PSP).norm();
  }
  return scale > 0 ? r / scale : r;
}

double AreSolution::min_eigenvalue() const {
  return P.size() ? Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P, Eigen::EigenvaluesOnly).eigenvalues().minCoeff() : 0.0;
}

AreSolution solve_hamiltonian_are(const Eigen::MatrixXd& A, const Eigen::MatrixXd& S,
                                  const Eigen::MatrixXd& Q, const AreOptions& options,
                                  bool require_psd) {
  const Eigen::Index n = A.rows();
  AreSolution sol;
  if (A.cols() != n || S.rows() != n || S.cols() != n || Q.rows() != n || Q.cols() != n)
    throw DesignError("solve_hamiltonian_are: A, S, Q must all be n-by-n");

  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -S, -Q, -A.transpose();
  const double h_norm = std::max(H.cwiseAbs().colwise().sum().maxCoeff(), 1e-300);

  const OrderedSchur schur = ordered_real_schur(std::move(H));
  sol.axis_distance = schur.eigenvalues.real().cwiseAbs().minCoeff() / h_norm;
  if (sol.axis_distance <= options.axis_tolerance) {
    sol.failure = "the Hamiltonian has eigenvalues on the imaginary axis (distance " +
                  std::to_string(sol.axis_distance) + " relative to ||H||)";
    return sol;
  }
  if (schur.stable_count != n) {
    sol.failure = "the Hamiltonian has " + std::to_string(schur.stable_count) +
                  " stable eigenvalues, expected " + std::to_string(n);
    return sol;
  }
  const Eigen::MatrixXd X1 = schur.U.topLeftCorner(n, n);
  const Eigen::MatrixXd X2 = schur.U.bottomLeftCorner(n, n);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(X1.transpose());
  sol.rcond_x1 = lu.rcond();
  if (!(sol.rcond_x1 > options.min_rcond)) {
    sol.failure = "X1 of the stable subspace is singular (rcond " + std::to_string(sol.rcond_x1) +
                  "): no finite stabilising solution";
    return sol;
  }
  // P X1 = X2  <=>  X1' P' = X2'
  Eigen::MatrixXd P = lu.solve(X2.transpose()).transpose();
  P = 0.5 * (P + P.transpose()).eval();
  sol.P = P;
  if (options.compute_residual) sol.relative_residual = are_relative_residual(A, S, Q, P);
  if (!P.allFinite()) {
    sol.failure = "the solution is not finite";
    return sol;
  }
  // P >= -tau I, tau = psd_tolerance max(|P|, 1): a Cholesky factorisation of
  // P + tau I (n^3/3 flops) decides it; the eigenvalue is computed only to
  // name it when the test fails (min_eigenvalue() computes it on demand).
  const double tau = options.psd_tolerance * std::max(P.cwiseAbs().maxCoeff(), 1.0);
  sol.psd = n == 0 || Eigen::LLT<Eigen::MatrixXd>(P + tau * Eigen::MatrixXd::Identity(n, n)).info() == Eigen::Success;
  if (require_psd && !sol.psd) {
    sol.failure = "the stabilising solution is not positive semi-definite (lambda_min = " + std::to_string(sol.min_eigenvalue()) + ")";
    return sol;
  }
  sol.solved = true;
  return sol;
}

LqrDesign lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R, const Eigen::MatrixXd& N_in) {
  const Eigen::Index n = A.rows(), m = B.cols();
  const Eigen::MatrixXd N = N_in.size() ? N_in : Eigen::MatrixXd::Zero(n, m);
  if (B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m || R.cols() != m ||
      N.rows() != n || N.cols() != m)
    throw DesignError("lqr: matrix dimensions do not conform");
  const Eigen::LLT<Eigen::MatrixXd> r_llt(R);
  if (r_llt.info() != Eigen::Success) throw DesignError("lqr: R must be positive definite");
  const Eigen::MatrixXd RinvBt = r_llt.solve(B.transpose());
  const Eigen::MatrixXd RinvNt = r_llt.solve(N.transpose());
  const Eigen::MatrixXd At = A - B * RinvNt;
  const Eigen::MatrixXd S = B * RinvBt;
  const Eigen::MatrixXd Qt = Q - N * RinvNt;
  LqrDesign d;
  d.are = solve_hamiltonian_are(At, 0.5 * (S + S.transpose()), 0.5 * (Qt + Qt.transpose()));
  if (!d.are.solved) throw DesignError("lqr: " + d.are.failure);
  d.P = d.are.P;
  d.F = -(RinvBt * d.P + RinvNt);
  return d;
}

}  // namespace hfc
