#include "synthesis/state_space.hpp"

#include <cmath>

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

StateSpace balanced(const StateSpace& sys) {
  sys.check_dimensions("balanced");
  StateSpace s = sys;
  const Eigen::Index n = s.states();
  for (int sweep = 0; sweep < 100; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      // Off-diagonal 1-norms of the state's column of [A; C] and row of [A B].
      const double c = s.A.col(i).cwiseAbs().sum() - std::abs(s.A(i, i)) + s.C.col(i).cwiseAbs().sum();
      const double r = s.A.row(i).cwiseAbs().sum() - std::abs(s.A(i, i)) + s.B.row(i).cwiseAbs().sum();
      if (c == 0 || r == 0) continue;
      double f = 1;
      double cc = c, rr = r;
      while (cc < rr / 2) cc *= 2, rr /= 2, f *= 2;
      while (cc >= rr * 2) cc /= 2, rr *= 2, f /= 2;
      if ((cc + rr) >= 0.95 * (c + r)) continue;  // dgebal's convergence test
      // z_i = x_i / f: column i times f, row i divided by f.
      s.A.col(i) *= f;
      s.C.col(i) *= f;
      s.A.row(i) /= f;
      s.B.row(i) /= f;
      changed = true;
    }
    if (!changed) break;
  }
  return s;
}

double spectral_abscissa(const Eigen::MatrixXd& M) {
  if (M.rows() == 0) return -std::numeric_limits<double>::infinity();
  return eigenvalues(M).real().maxCoeff();
}

bool is_hurwitz(const Eigen::MatrixXd& M, double tolerance) { return spectral_abscissa(M) < -tolerance; }

}  // namespace hfc
