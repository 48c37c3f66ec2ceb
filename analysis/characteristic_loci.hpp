#pragma once
// Characteristic loci (the eigenvalues of G(s) along the Nyquist D-contour) and
// the generalised Nyquist stability test for K = k I (MacFarlane & Postlethwaite),
// used in Section 2.4.1.3 to pick the outer-loop gain k_p.
//
// The contour runs clockwise: up the imaginary axis from -j w_max to +j w_max,
// detouring to the right of every open-loop pole on the axis along a semicircle
// of radius `indentation_radius`, then back along the arc |s| = w_max. Poles
// within `axis_tolerance` of the axis are treated as on it (and so counted as
// stable), never by an exact comparison with zero.
#include <Eigen/Dense>
#include <complex>
#include <string>
#include <vector>

#include "analysis/gain_certificate.hpp"
#include "synthesis/state_space.hpp"

namespace hfc {

struct ContourOptions {
  double w_max = 0;               ///< arc radius; 0 chooses 1e4 * max(1, |poles|)
  double axis_tolerance = 1e-7;   ///< |Re p| <= tol * max(1, |p|): p is on the axis
  double indentation_radius = 0;  ///< 0 chooses 1e-4 * the smallest nonzero pole modulus
  int points_per_decade = 40;     ///< initial sampling of the imaginary axis
  double max_relative_step = 0.02;///< refine until each locus moves less than this, relative
  double max_angle_step = 0.05;   ///< ... and turns less than this about the origin (rad)
  int max_points = 60000;
};

enum class ContourPiece { NegativeAxis, Indentation, PositiveAxis, Arc };

struct CharacteristicLoci {
  std::vector<std::complex<double>> s;  ///< contour points in clockwise order
  std::vector<ContourPiece> piece;
  /// lambda(i, j): locus i at s[j]; each row is one locus tracked continuously
  /// (optimal matching between neighbouring points, refined where loci approach).
  Eigen::MatrixXcd lambda;
  std::vector<std::complex<double>> axis_poles;  ///< open-loop poles treated as on the axis
  int rhp_poles = 0;  ///< open-loop poles strictly to the right of the contour
  double w_max = 0, indentation_radius = 0;
};

/// Preconditions: G square; no transmission of infinite gain at s = infinity (proper).
CharacteristicLoci characteristic_loci(const StateSpace& G, const ContourOptions& options = {});

/// Counter-clockwise winding of all loci together about `point` (their
/// argument increments summed), from the sampled loci.
int loci_winding(const CharacteristicLoci& loci, std::complex<double> point);

struct GainInterval {
  double low = 0, high = 0;     ///< the open interval (low, high); high may be k_max (closed)
  double representative = 0;    ///< the k at which the interval was classified
  int nyquist_closed_loop_rhp = 0;  ///< Z = P - (ccw winding of det(I + kG) about 0)
  int loci_closed_loop_rhp = 0;     ///< the same from the tracked loci about -1/k
  double closed_loop_abscissa = 0;  ///< max Re eig of the closed loop, at several k in the interval
  bool stable = false;              ///< the Nyquist verdict
  bool consistent = false;          ///< Nyquist, loci and eigenvalue verdicts all agree
};

/// A crossing of the negative real axis by a locus on the imaginary axis:
/// det(I + k G(j w)) = 0, so the loop closed with k has an eigenvalue at j w.
struct LociCrossing {
  double k = 0, w = 0;
  bool confirmed = false;  ///< A(k) has an eigenvalue at j w (relative 1e-6)
};

struct NyquistGainRange {
  double k_max = 0;
  int open_loop_rhp_poles = 0;
  int open_loop_axis_poles = 0;
  /// Gains below this move a closed-loop pole inside the indentation around an
  /// open-loop axis pole, where the contour cannot see it; 0 when no locus
  /// crosses the negative real axis on an indentation. Verdicts hold above it.
  double k_resolution = 0;
  /// k = -1/x where a locus crosses the real axis at x < 0, ascending
  std::vector<double> critical_gains;
  std::vector<LociCrossing> crossings;  ///< the same with their frequencies, ascending in k
  std::vector<GainInterval> intervals;  ///< a partition of (k_resolution, k_max]
  /// The independent certificate from the closed-loop matrix alone.
  GainCertificate certificate;
  /// The loci's stable set equals the certificate's on (k_resolution, k_max],
  /// every end to 1e-6 relative (crossings are bisected to rounding along the
  /// axis, the certificate's gains are QZ eigenvalues: both ~1e-12 here).
  bool certificate_agrees = false;
  std::string disagreement;  ///< why not verified, for the refusal
  /// Nyquist, loci and eigenvalue verdicts agree in every interval, every
  /// crossing is confirmed by an eigenvalue at j w.
  bool consistent() const;
  /// consistent() and the certificate is valid and agrees: the only state in
  /// which a k set may be printed as a result.
  bool verified() const;
  /// The stable intervals merged, as (low, high) pairs.
  std::vector<std::pair<double, double>> stable_intervals() const;
  /// The stabilising set as text, e.g. "(0, 10000]" or "(0, 2.5) U (4, 10000]".
  std::string stabilising_set() const;
  /// The certificate's stable set within (0, k_resolution], where the loci
  /// cannot judge ("empty" when k_resolution is 0): one computation only,
  /// reported as such.
  std::string below_resolution_set() const;
  /// True if every k in (0, k_max] stabilises.
  bool all_stable() const;
};

/// The set of k in (0, k_max] for which u = -k y stabilises G, by the
/// generalised Nyquist theorem, confirmed by closed-loop eigenvalues and by
/// the independent certificate (gain_certificate.hpp). Check verified()
/// before using the set: callers that print it must refuse otherwise.
NyquistGainRange stabilising_gain_range(const StateSpace& G, double k_max,
                                        const ContourOptions& options = {});

/// Throws DesignError naming `what`, with the loci's set, the certificate's
/// set and every disagreement, unless r.verified(): the refusal behind every
/// printed k set.
void require_verified(const NyquistGainRange& r, const std::string& what);

/// Closed-loop RHP poles of u = -K y around G by the generalised Nyquist
/// theorem: Z = P - (ccw winding of det(I + G K) about 0) on the D-contour.
/// Independent of the closed-loop eigenvalues; holds when no closed-loop pole
/// lies inside an indentation (radius in ContourOptions).
int nyquist_closed_loop_rhp(const StateSpace& G, const Eigen::MatrixXd& K, const ContourOptions& options = {});

/// Max real part of the eigenvalues of the loop closed with u = -k y.
double closed_loop_abscissa(const StateSpace& G, double k);

}  // namespace hfc
