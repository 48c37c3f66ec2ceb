#include "synthesis/riccati.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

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
  if (!A.allFinite() || !S.allFinite() || !Q.allFinite()) {
    sol.failure = "A, S or Q has a non-finite entry";
    return sol;
  }
  auto fmt = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };

  // SB02MD's general scaling: solve for Y = P / rho with (rho S, Q / rho).
  const double q_norm = Q.cwiseAbs().colwise().sum().maxCoeff(), s_norm = S.cwiseAbs().colwise().sum().maxCoeff();
  const double rho = options.scale && n > 0 && q_norm > s_norm && s_norm > 0 ? q_norm / s_norm : 1.0;
  sol.scaling = rho;
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -rho * S, -Q / rho, -A.transpose();
  const double h_norm = std::max(H.cwiseAbs().colwise().sum().maxCoeff(), 1e-300);

  OrderedSchur schur;
  try {
    schur = ordered_real_schur(std::move(H));
  } catch (const std::runtime_error& e) {
    sol.failure = std::string("the Schur decomposition of the Hamiltonian failed (") + e.what() + ")";
    return sol;
  }
  sol.axis_distance = n ? schur.eigenvalues.real().cwiseAbs().minCoeff() / h_norm : 1.0;
  if (sol.axis_distance <= options.axis_tolerance) {
    sol.failure = "the Hamiltonian has eigenvalues on the imaginary axis (distance " + fmt(sol.axis_distance) +
                  " relative to ||H||, tolerance " + fmt(options.axis_tolerance) + ")";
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
    sol.failure = "X1 of the stable subspace is singular (rcond " + fmt(sol.rcond_x1) +
                  "): no finite stabilising solution";
    return sol;
  }
  // P X1 = X2  <=>  X1' P' = X2', then undo the scaling.
  Eigen::MatrixXd P = rho * lu.solve(X2.transpose()).transpose();
  P = 0.5 * (P + P.transpose()).eval();
  sol.P = P;
  if (!P.allFinite()) {
    sol.failure = "the solution is not finite";
    return sol;
  }
  // The explicit checks: A - S P Hurwitz (the solution is the stabilising
  // one), and the residual small (it solves the equation at all).
  // The explicit checks: the residual (it solves the equation at all) and
  // A - S P Hurwitz (it is the stabilising solution). The latter by
  // Lyapunov's theorem where it applies: with M = A - S P,
  //   M'P + P M = A'P + P A - 2 P S P =: -W,
  // so P > 0 and W > 0 (two Cholesky factorisations, from the products the
  // residual needs anyway) prove M Hurwitz; otherwise (P or W only
  // semi-definite, or S indefinite as in H-infinity) by M's eigenvalues.
  // Measured: dgeev on M cost ~20 % of the whole solve for n <= 16.
  const Eigen::MatrixXd SP = S * P;
  const Eigen::MatrixXd AtP = A.transpose() * P;
  const Eigen::MatrixXd PSP = P * SP;
  {
    const double scale = 2 * AtP.norm() + Q.norm() + PSP.norm();
    const double r = (AtP + AtP.transpose() + Q - PSP).norm();
    sol.relative_residual = scale > 0 ? r / scale : r;
  }
  if (!(sol.relative_residual <= options.max_relative_residual)) {
    sol.failure = "the relative residual " + fmt(sol.relative_residual) + " exceeds " + fmt(options.max_relative_residual) +
                  ": no accurate solution";
    return sol;
  }
  const Eigen::MatrixXd W = 2 * PSP - AtP - AtP.transpose();
  const bool p_definite = n > 0 && Eigen::LLT<Eigen::MatrixXd>(P).info() == Eigen::Success;
  sol.hurwitz_by_lyapunov = p_definite && Eigen::LLT<Eigen::MatrixXd>(W).info() == Eigen::Success;
  sol.closed_loop_abscissa = std::numeric_limits<double>::quiet_NaN();
  if (!sol.hurwitz_by_lyapunov && n > 0) {
    try {
      sol.closed_loop_abscissa = eigenvalues(A - SP).real().maxCoeff();
    } catch (const std::runtime_error& e) {
      sol.failure = std::string("the eigenvalues of A - S P could not be computed (") + e.what() + ")";
      return sol;
    }
    if (!(sol.closed_loop_abscissa < 0)) {
      sol.failure = "A - S P is not Hurwitz (max Re = " + fmt(sol.closed_loop_abscissa) + "): no stabilising solution";
      return sol;
    }
  }
  // P >= -tau I, tau = psd_tolerance max(|P|, 1): a Cholesky factorisation of
  // P + tau I (n^3/3 flops) decides it; the eigenvalue is computed only to
  // name it when the test fails (min_eigenvalue() computes it on demand).
  const double tau = options.psd_tolerance * std::max(P.cwiseAbs().maxCoeff(), 1.0);
  sol.psd = n == 0 || p_definite || Eigen::LLT<Eigen::MatrixXd>(P + tau * Eigen::MatrixXd::Identity(n, n)).info() == Eigen::Success;
  if (require_psd && !sol.psd) {
    sol.failure = "the stabilising solution is not positive semi-definite (lambda_min = " + fmt(sol.min_eigenvalue()) + ")";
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
