#pragma once
// The tuning margin of the decentralised P outer loop, eq. (2.19)-(2.23):
// with K_p = k_p I + Delta (Delta diagonal), the loop stays stable for every
// Delta with ||Delta||_inf < 1 / ||G22||_inf, G22 = -(I + G_in k_p)^-1 G_in.
// Conservative (Delta is structured and real), so a K_p outside the box is
// then judged by its closed-loop eigenvalues.
#include <Eigen/Dense>
#include <string>

#include "analysis/hinf_norm.hpp"

namespace hfc {

struct TuningMargin {
  double k_p = 0;
  HinfNorm g22;                 ///< ||G22||_inf and its peak frequency
  double admissible_delta = 0;  ///< 1 / ||G22||_inf: the guaranteed deviation bound
};

/// Preconditions: G_in square; the nominal loop with K = k_p I stable
/// (throws DesignError otherwise: the small-gain argument needs a stable G22).
TuningMargin tuning_margin(const StateSpace& G_in, double k_p);

struct KpVerdict {
  Eigen::VectorXd diagonal;     ///< the proposed K_p = diag(...)
  double max_deviation = 0;     ///< max_i |K_ii - k_p| = ||Delta||_inf
  bool inside_guaranteed_box = false;
  double closed_loop_abscissa = 0;  ///< max Re eig of the loop closed with K_p
  int nyquist_closed_loop_rhp = 0;  ///< the independent count: Z = P - winding of det(I + G K_p)
  bool stable = false;          ///< certified: eigenvalues, Nyquist and (inside the box) (2.23) agree
  std::string verdict;          ///< one line for the report
};

/// Judges K_p by its closed-loop eigenvalues (certifiably_hurwitz) and by the
/// generalised Nyquist count of det(I + G_in K_p); inside the guaranteed box
/// (2.23) claims stability too. Throws DesignError, naming K_p and every
/// verdict, when they disagree: a verdict that is not certified is never returned.
KpVerdict assess_kp(const StateSpace& G_in, const TuningMargin& margin, const Eigen::VectorXd& diagonal);

}  // namespace hfc
