#include "synthesis/state_space.hpp"

#include "synthesis/lapack.hpp"

namespace hfc {

void StateSpace::check_dimensions(const std::string& what) const {
  const auto n = A.rows();
  auto fail = [&](const std::string& m) { throw DesignError(what + ": " + m); };
  if (A.cols() != n) fail("A must be square, got " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  if (B.rows() != n) fail("B must have " + std::to_string(n) + " rows (as A), got " + std::to_string(B.rows()));
  if (C.cols() != n) fail("C must have " + std::to_string(n) + " columns (as A), got " + std::to_string(C.cols()));
  if (D.rows() != C.rows() || D.cols() != B.cols())
    fail("D must be " + std::to_string(C.rows()) + "x" + std::to_string(B.cols()) + ", got " +
         std::to_string(D.rows()) + "x" + std::to_string(D.cols()));
}

double spectral_abscissa(const Eigen::MatrixXd& M) {
  if (M.rows() == 0) return -std::numeric_limits<double>::infinity();
  return eigenvalues(M).real().maxCoeff();
}

bool is_hurwitz(const Eigen::MatrixXd& M, double tolerance) { return spectral_abscissa(M) < -tolerance; }

}  // namespace hfc
