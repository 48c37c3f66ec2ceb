#pragma once
// Continuous-time algebraic Riccati equations through the stable invariant
// subspace of the Hamiltonian, computed by an ordered real Schur decomposition
// (Laub 1979). One core serves both the LQR/CARE and the H-infinity ARE (2.17).
#include <Eigen/Dense>
#include <limits>
#include <string>

namespace hfc {

struct AreOptions {
  /// An eigenvalue of H with |Re| <= axis_tolerance * ||H||_1 counts as lying on
  /// the imaginary axis: no stabilising solution then exists (or none is computable).
  double axis_tolerance = 1e-10;
  /// X1 with a reciprocal condition number below this is treated as singular.
  double min_rcond = 1e-14;
  /// Accept P as positive semi-definite if lambda_min(P) >= -psd_tolerance * ||P||.
  double psd_tolerance = 1e-9;
  /// The relative residual is a diagnostic (it decides nothing); a bisection
  /// step that only needs "solved or not" may skip it (relative_residual stays NaN).
  bool compute_residual = true;
};

struct AreSolution {
  bool solved = false;       ///< a stabilising solution was found
  std::string failure;       ///< why not, in words (empty when solved)
  Eigen::MatrixXd P;         ///< the stabilising solution, symmetrised
  double relative_residual = std::numeric_limits<double>::quiet_NaN();  ///< see are_relative_residual (NaN if not computed)
  bool psd = false;              ///< P >= -psd_tolerance max(|P_ij|, 1) I (Cholesky test)
  double min_eigenvalue() const;  ///< lambda_min(P), computed on demand (O(n^3))
  double rcond_x1 = 0;           ///< reciprocal condition estimate of X1 in P = X2 X1^-1
  double axis_distance = 0;      ///< min |Re lambda(H)| / ||H||_1
};

/// Solves  A'P + P A + Q - P S P = 0  (S, Q symmetric) for the stabilising P
/// (A - S P Hurwitz) and, unless `require_psd` is false, P >= 0.
/// Preconditions: A n-by-n, S and Q n-by-n symmetric.
AreSolution solve_hamiltonian_are(const Eigen::MatrixXd& A, const Eigen::MatrixXd& S,
                                  const Eigen::MatrixXd& Q, const AreOptions& options = {},
                                  bool require_psd = true);

/// ||A'P + PA + Q - PSP||_F / (||A'P||_F + ||PA||_F + ||Q||_F + ||PSP||_F): the
/// backward-error style residual the tests bound by 1e-10.
double are_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& S,
                             const Eigen::MatrixXd& Q, const Eigen::MatrixXd& P);

/// Linear-quadratic regulator: minimises the integral of x'Qx + u'Ru + 2x'Nu.
/// Returns the gain in the thesis's sign convention, u = F x.
struct LqrDesign {
  Eigen::MatrixXd F, P;
  AreSolution are;
};
LqrDesign lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R, const Eigen::MatrixXd& N = Eigen::MatrixXd());

}  // namespace hfc
