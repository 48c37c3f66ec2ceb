#pragma once
// The H-infinity norm of a stable LTI system, computed exactly (to a stated
// relative tolerance) by the Hamiltonian level-set iteration of Bruinsma and
// Steinbuch (1990): for a level gamma, the imaginary eigenvalues of a
// Hamiltonian M(gamma) are the frequencies where a singular value of G(jw)
// equals gamma; the midpoints between them raise the lower bound quadratically.
// The imaginary eigenvalues come from Van Loan's square-reduced method
// (synthesis/hamiltonian_eigenvalues.hpp), with the full eigenvalue problem as
// the fallback where its accuracy is in doubt.
#include "synthesis/state_space.hpp"

namespace hfc {

struct HinfNorm {
  double lower = 0;           ///< a singular value attained at peak_frequency
  double upper = 0;           ///< no singular value exceeds it anywhere
  double peak_frequency = 0;  ///< rad/s
  int iterations = 0;
  int full_eigenvalue_levels = 0;  ///< levels decided by dgeev on the full Hamiltonian (see hinf_norm.cpp)
  double value() const { return lower; }
};

/// Precondition: A Hurwitz (throws DesignError otherwise: the norm is infinite).
/// On return (upper - lower) <= 2 * relative_tolerance * lower.
HinfNorm hinf_norm(const StateSpace& sys, double relative_tolerance = 1e-9);

/// Largest sigma_max over a frequency grid: a lower bound, used only as a cross-check.
HinfNorm grid_peak_gain(const StateSpace& sys, double w_min, double w_max, int points);

}  // namespace hfc
