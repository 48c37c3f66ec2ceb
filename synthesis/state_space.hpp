#pragma once
// A continuous-time LTI system  x' = A x + B u,  y = C x + D u.
#include <Eigen/Dense>
#include <stdexcept>
#include <string>

namespace hfc {

/// Thrown by design-time tools (never by onboard code) when an input violates a
/// documented precondition. The message names the offending field or assumption.
class DesignError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;

  Eigen::Index states() const { return A.rows(); }
  Eigen::Index inputs() const { return B.cols(); }
  Eigen::Index outputs() const { return C.rows(); }

  /// Throws DesignError naming `what` if the four matrices do not conform.
  void check_dimensions(const std::string& what) const;
};

/// The same transfer function in balanced state coordinates: x = T z with T
/// diagonal, powers of two (so exact in floating point), chosen by Osborne's
/// iteration so that each state's row of [A B] and column of [A; C] have
/// equal 1-norms (as LAPACK's dgebal does for A alone, and MATLAB's ssbal for
/// the system). Frequency responses of badly scaled models lose digits
/// without it.
StateSpace balanced(const StateSpace& sys);

/// True if every eigenvalue of M has real part < -tolerance.
bool is_hurwitz(const Eigen::MatrixXd& M, double tolerance = 0.0);
/// Largest real part of the eigenvalues of M (the spectral abscissa).
double spectral_abscissa(const Eigen::MatrixXd& M);

}  // namespace hfc
