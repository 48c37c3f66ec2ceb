#pragma once
// An independent certificate of the set of k for which u = -k y stabilises a
// strictly proper square G, computed from the closed-loop matrix alone
// (no frequency response, no loci): it is the second computation behind every
// k set the generalised Nyquist test (characteristic_loci.hpp) reports.
//
// With D = 0 the closed loop is A(k) = A - k B C, affine in k. Its stability
// can only change where an eigenvalue touches the imaginary axis: at 0, where
// det A(k) = 0, or as a pair +-jw, where two eigenvalues sum to zero and the
// bialternate product 2 A(k) (.) I (eigenvalues lambda_i + lambda_j, i < j) is
// singular (Fuller 1968; Guckenheimer, Myers and Sturmfels 1997). Both matrices
// are affine in k, so the candidate gains are the real generalised eigenvalues
// of two pencils. Between neighbouring candidates stability cannot change;
// each piece is judged by the eigenvalues of A(k) inside it, and each change
// of verdict must sit on a gain where A(k) really has an eigenvalue on the axis.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "synthesis/state_space.hpp"

namespace hfc {

/// Relative distance to the imaginary axis below which a closed-loop
/// eigenvalue counts as marginal, not stable: Re(lambda) must be below
/// -kMarginalTolerance * max(1, |lambda|). Dense eigenvalues of the small,
/// well-scaled closed loops here are accurate to ~1e-13 relative; 1e-9 keeps a
/// margin of four orders for clustered or defective eigenvalues.
inline constexpr double kMarginalTolerance = 1e-9;

/// True if every eigenvalue of M lies left of the marginal band above.
bool certifiably_hurwitz(const Eigen::MatrixXd& M);

/// "M is Hurwitz" judged twice: by its eigenvalues (with the marginal band)
/// and by Lyapunov's theorem, M' X + X M = -I having a solution X > 0
/// (solved densely through its Kronecker form, so n <= 40).
struct HurwitzCertificate {
  double abscissa = 0;             ///< max Re eig(M)
  bool by_eigenvalues = false;
  bool by_lyapunov = false;
  double lyapunov_min_eigenvalue = 0;  ///< lambda_min(X); NaN when no solution
  bool agree() const { return by_eigenvalues == by_lyapunov; }
  bool hurwitz() const { return by_eigenvalues && by_lyapunov; }
  /// One line with both verdicts, for reports and refusals.
  std::string text() const;
};
/// Throws DesignError for n > 40 (the dense Lyapunov solve would be n^6).
HurwitzCertificate certify_hurwitz(const Eigen::MatrixXd& M);

/// Bialternate product 2 M (.) I (size n(n-1)/2): the action of M on the
/// exterior square, whose eigenvalues are lambda_i + lambda_j for i < j.
Eigen::MatrixXd bialternate_sum(const Eigen::MatrixXd& M);

struct CertifiedPiece {
  double low = 0, high = 0;  ///< the open piece (low, high); the last one is closed at k_max
  double sample_k = 0;       ///< where its eigenvalues were taken
  double closed_loop_abscissa = 0;
  int closed_loop_rhp = 0;   ///< eigenvalues with Re > 0 at sample_k
  bool stable = false;
};

struct GainCertificate {
  double k_max = 0;
  /// Real generalised eigenvalues in (0, k_max) of (A, B C) and of
  /// (2A (.) I, 2BC (.) I), sorted: every gain where an eigenvalue of A(k) can
  /// touch the axis (spurious ones, e.g. real pairs +-sigma, only split pieces).
  std::vector<double> candidate_gains;
  std::vector<CertifiedPiece> pieces;   ///< a partition of (0, k_max] at the candidates
  /// Gains where the verdict changes between neighbouring pieces, and
  /// isolated marginal gains between two stable pieces; at each, A(k) was
  /// checked to have an eigenvalue on the axis.
  std::vector<double> boundaries;
  bool singular_pencil = false;  ///< a pencil is singular: two eigenvalues sum to 0 for every k
  bool valid = false;            ///< all boundary checks held
  std::string failure;           ///< why not valid

  /// The stable pieces merged into intervals, as (low, high) pairs.
  std::vector<std::pair<double, double>> stable_intervals() const;
  /// The stabilising set as text, e.g. "(0, 2.19)" or "(0, 2.5) U (4, 100]".
  std::string stabilising_set() const;
  /// True if k in (0, k_max] is in a stable piece (k on a boundary: false).
  bool stable_at(double k) const;
};

/// Preconditions: G square, strictly proper (D = 0; throws DesignError naming
/// D otherwise), k_max > 0.
GainCertificate eigenvalue_gain_certificate(const StateSpace& G, double k_max);

/// The text form shared by every k set in the reports: "(a, b) U (c, d]",
/// with "]" where the last interval ends at k_max, "empty" for none.
std::string interval_set_text(const std::vector<std::pair<double, double>>& intervals, double k_max);

}  // namespace hfc
