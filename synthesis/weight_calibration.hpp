#pragma once
// Weight calibration: find the weighting matrices C_12, D_12 (and, where the
// source is illegible, entries of the disturbance matrix E) for which the
// gamma iteration of hinf_state_feedback.hpp reproduces a published gain set
// (gamma_star and F). Used to reconstruct the thesis's missing weights.
#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

#include "synthesis/hinf_state_feedback.hpp"

namespace hfc {

struct CalibrationParameter {
  enum class Matrix { C, D, E };
  Matrix matrix;
  Eigen::Index row, col;
  /// Positive parameters (weights) are optimised on a log scale and stay > 0;
  /// others (entries of E) are optimised as they are.
  bool positive = true;
};

struct CalibrationProblem {
  HinfProblem start;  ///< A, B fixed; C, D, E hold the starting values
  std::vector<CalibrationParameter> free;
  Eigen::MatrixXd F_reference;
  double gamma_star_reference = 0;
  double gamma_margin = 0.01;      ///< the gain is compared at gamma_star + margin
  double F_resolution = 1e-4;      ///< one unit in the last printed digit of F
  double gamma_resolution = 1e-4;  ///< ... and of gamma_star
  int max_evaluations = 6000;
  /// Called every 100 evaluations with (evaluations, best objective so far).
  std::function<void(int, double)> progress;
};

struct CalibrationResult {
  HinfProblem calibrated;
  double gamma_star = 0;
  Eigen::MatrixXd F;                 ///< at gamma_star + margin
  Eigen::MatrixXd F_error;           ///< F - F_reference
  double gamma_star_error = 0;       ///< gamma_star - reference
  /// Largest |error| over F and gamma_star in units of the printed resolution;
  /// <= 0.5 means every printed digit is reproduced.
  double worst_error_in_resolution_units = 0;
  bool reproduces_printed_digits() const { return worst_error_in_resolution_units <= 0.5; }
  int evaluations = 0;
};

/// Minimises the squared errors of F and gamma_star, each measured in units of
/// its printed resolution, with NLopt (Subplex, then BOBYQA to polish).
CalibrationResult calibrate_weights(const CalibrationProblem& problem);

}  // namespace hfc
