#pragma once
// Frequency responses of MIMO LTI systems.
#include <Eigen/Dense>
#include <complex>
#include <vector>

#include "synthesis/state_space.hpp"

namespace hfc {

/// G(s) = C (sI - A)^-1 B + D at many points: A is reduced once to upper
/// Hessenberg form H = Q'AQ, after which each point costs O(n^2 m) instead of
/// the O(n^3) of a dense solve.
class FrequencyEvaluator {
 public:
  explicit FrequencyEvaluator(const StateSpace& sys);
  /// Precondition: s is not an eigenvalue of A.
  Eigen::MatrixXcd operator()(std::complex<double> s) const;
  double sigma_max(double omega) const;

 private:
  Eigen::MatrixXd H_, B_, C_, D_;
};

/// G(s) = C (sI - A)^-1 B + D. Precondition: s is not an eigenvalue of A.
Eigen::MatrixXcd evaluate(const StateSpace& sys, std::complex<double> s);
/// Largest singular value of G(j omega).
double sigma_max(const StateSpace& sys, double omega);
/// Singular values of G(j omega), largest first.
Eigen::VectorXd singular_values(const StateSpace& sys, double omega);
/// n log-spaced frequencies in [w_min, w_max] (rad/s).
std::vector<double> log_frequencies(double w_min, double w_max, int n);

}  // namespace hfc
