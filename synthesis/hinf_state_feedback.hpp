#pragma once
// State-feedback H-infinity control, Section 2.4.1.1, eq. (2.15)-(2.17):
//   x' = A x + B u + E w,   h = C x + D u   (C = C_12, D = D_12),   u = F x.
// gamma_star is the infimum of the gamma for which (2.17) has a stabilising
// P >= 0; the gain is computed at gamma = gamma_star + margin, as the thesis does.
#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

#include "synthesis/riccati.hpp"

namespace hfc {

struct HinfProblem {
  Eigen::MatrixXd A, B, E, C, D;
  /// Throws DesignError naming `what` and the matrix if dimensions do not conform.
  void check_dimensions(const std::string& what) const;
};

/// The regular-problem assumptions of [83]: D'D nonsingular, (A, B) stabilisable,
/// (A, B, C, D) free of invariant zeros on the imaginary axis. Each violation is
/// reported in words.
struct RegularityCheck {
  bool dtd_full_rank = false;
  double dtd_rcond = 0;
  bool stabilisable = false;
  bool no_imaginary_axis_zeros = false;
  std::vector<std::string> violations;
  bool regular() const { return violations.empty(); }
};
RegularityCheck check_regular_problem(const HinfProblem& p, double tolerance = 1e-9);

struct GammaSearchOptions {
  double upper_bound = 1e3;          ///< the search starts here; it must be feasible
  double relative_tolerance = 1e-6;  ///< (gamma_high - gamma_low) / gamma_high at exit
  /// gamma = gamma_star + max(margin, relative_margin * gamma_star); their
  /// maximum must be > 0. An absolute margin alone is 12 % of the HeLion's
  /// gamma* = 0.08 but 0.06 % of a gamma* = 17, whose gains then sit at the
  /// edge of feasibility; the relative one scales with the problem.
  double margin = 0.01;
  double relative_margin = 0;
  int max_iterations = 200;
  AreOptions are;
  /// Called after every bisection step with (iteration, gamma_low, gamma_high).
  std::function<void(int, double, double)> progress;
};

/// Solves (2.17) at a fixed gamma. `solved` is false if gamma is infeasible.
AreSolution solve_hinf_are(const HinfProblem& p, double gamma, const AreOptions& options = {});
/// Eq. (2.16): F = -(D'D)^-1 (D'C + B'P).
Eigen::MatrixXd hinf_gain(const HinfProblem& p, const Eigen::MatrixXd& P);

struct HinfDesign {
  double gamma_star = 0;   ///< = gamma_high, the smallest gamma found feasible
  double gamma_low = 0;    ///< largest gamma found infeasible (0 if none below gamma_high was)
  double gamma_high = 0;
  double gamma = 0;        ///< the design gamma, gamma_star + max(margin, relative_margin gamma_star)
  int iterations = 0;
  Eigen::MatrixXd F, P;
  double relative_residual = 0;  ///< of (2.17) at gamma
  double min_eigenvalue_P = 0;
  Eigen::VectorXcd closed_loop_poles;  ///< eigenvalues of A + B F
  double spectral_abscissa = 0;        ///< max Re of those
};

/// gamma iteration then the gain at gamma_star + margin. Throws DesignError if
/// the problem is not regular, or no gamma up to upper_bound is feasible.
HinfDesign design_hinf_state_feedback(const HinfProblem& p, const GammaSearchOptions& options = {});

}  // namespace hfc
