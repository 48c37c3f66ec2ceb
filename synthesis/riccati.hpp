#pragma once
// Continuous-time algebraic Riccati equations through the stable invariant
// subspace of the Hamiltonian, computed by an ordered real Schur decomposition
// (Laub 1979). One core serves both the LQR/CARE and the H-infinity ARE (2.17).
#include <Eigen/Dense>
#include <limits>
#include <string>

namespace hfc {

struct AreOptions {
  /// An eigenvalue of the (scaled) Hamiltonian with |Re| <= axis_tolerance *
  /// ||H||_1 counts as lying on the imaginary axis: the stable subspace is
  /// then undecidable and the problem is refused. Calibrated on CAREX
  /// (tests/synthesis/test_carex.cpp): the solvable cases closest to the axis
  /// are 2.8 at its default (1.0e-13), 2.4 at eps = 1e-12 (3.3e-13) and 4.4
  /// (n = 421, 2.5e-14), all solved by the Schur method as accurately as by
  /// SB02MD; the cases with eigenvalues truly on the axis (2.7 and 2.8 at
  /// eps = 1e-8) come out at 3.4e-17 and 0. 1e-14 (45 eps) lies between. It is
  /// not the only guard: A - S P Hurwitz and the residual are checked after.
  double axis_tolerance = 1e-14;
  /// X1 with a reciprocal condition number below this is treated as singular.
  double min_rcond = 1e-14;
  /// Accept P as positive semi-definite if lambda_min(P) >= -psd_tolerance * ||P||.
  double psd_tolerance = 1e-9;
  /// A P whose relative residual exceeds this is no solution (refused), and
  /// neither is one whose closed loop A - S P is not Hurwitz: both are
  /// checked after every solve, so a wrong "solved" cannot come out. 1e-2:
  /// ill-conditioned CAREX cases (2.7 at its default) are solved by SB02MD
  /// to 1e-3 and no better; a residual near 1 (unscaled 2.6 at eps = 1e8)
  /// is no solution at all.
  double max_relative_residual = 1e-2;
  /// Scale the Hamiltonian as SB02MD's SCAL = 'G' does (Q by 1/rho, S by
  /// rho, rho = ||Q||_1 / ||S||_1 when ||Q|| > ||S|| > 0), and the solution
  /// back by rho. Off reproduces the unscaled Schur method.
  bool scale = true;
};

struct AreSolution {
  bool solved = false;       ///< a stabilising solution was found
  std::string failure;       ///< why not, in words (empty when solved)
  Eigen::MatrixXd P;         ///< the stabilising solution, symmetrised
  double relative_residual = std::numeric_limits<double>::quiet_NaN();  ///< see are_relative_residual (NaN before the solve)
  bool psd = false;              ///< P >= -psd_tolerance max(|P_ij|, 1) I (Cholesky test)
  double min_eigenvalue() const;  ///< lambda_min(P), computed on demand (O(n^3))
  double rcond_x1 = 0;           ///< reciprocal condition estimate of X1 in P = X2 X1^-1
  double axis_distance = 0;      ///< min |Re lambda(H)| / ||H||_1 (the scaled H)
  double scaling = 1;            ///< rho of AreOptions::scale (1: none)
  /// A - S P proved Hurwitz by Lyapunov (P > 0 and -(M'P + P M) > 0); when
  /// false it was proved by its eigenvalues and closed_loop_abscissa holds
  /// their max real part (NaN when Lyapunov decided).
  bool hurwitz_by_lyapunov = false;
  double closed_loop_abscissa = 0;
};

/// Solves  A'P + P A + Q - P S P = 0  (S, Q symmetric) for the stabilising P
/// (A - S P Hurwitz) and, unless `require_psd` is false, P >= 0.
/// Preconditions: A n-by-n, S and Q n-by-n symmetric (DesignError otherwise).
/// Never throws for numerical trouble: a LAPACK failure is a refusal with
/// its reason, and "solved" means the residual and A - S P were checked.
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
