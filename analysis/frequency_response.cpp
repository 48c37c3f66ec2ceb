#include "analysis/frequency_response.hpp"

#include <cmath>

namespace hfc {
namespace {

// sigma_max from the smaller Gram matrix: the largest eigenvalue of G^H G or
// G G^H carries a relative error of a few eps (it is the Gram matrix's norm),
// at a fraction of an SVD's cost; 2 x 2 in closed form.
double largest_singular_value(const Eigen::MatrixXcd& g) {
  if (g.rows() == 1 || g.cols() == 1) return g.norm();
  const Eigen::MatrixXcd gram = g.rows() <= g.cols() ? Eigen::MatrixXcd(g * g.adjoint()) : Eigen::MatrixXcd(g.adjoint() * g);
  if (gram.rows() == 2) {
    const double a = gram(0, 0).real(), d = gram(1, 1).real(), half = 0.5 * (a - d);
    return std::sqrt(0.5 * (a + d) + std::sqrt(half * half + std::norm(gram(0, 1))));
  }
  return std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>(gram, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff()));
}

}  // namespace

FrequencyEvaluator::FrequencyEvaluator(const StateSpace& sys) : D_(sys.D) {
  if (sys.states() == 0) {
    B_ = sys.B;
    C_ = sys.C;
    return;
  }
  const Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd(sys.A);
  H_ = hd.matrixH();
  const Eigen::MatrixXd Q = hd.matrixQ();
  B_ = Q.transpose() * sys.B;
  C_ = sys.C * Q;
}

Eigen::MatrixXcd FrequencyEvaluator::operator()(std::complex<double> s) const {
  using cd = std::complex<double>;
  const Eigen::Index n = H_.rows();
  if (n == 0) return D_.cast<cd>();
  // Gaussian elimination of the upper Hessenberg (sI - H) with partial pivoting
  // between neighbouring rows, applied to the right-hand side B as it goes.
  Eigen::MatrixXcd M = -H_.cast<cd>();
  M.diagonal().array() += s;
  Eigen::MatrixXcd X = B_.cast<cd>();
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    if (std::abs(M(k + 1, k)) > std::abs(M(k, k))) {
      M.row(k).tail(n - k).swap(M.row(k + 1).tail(n - k));
      X.row(k).swap(X.row(k + 1));
    }
    if (M(k + 1, k) == cd(0)) continue;
    const cd l = M(k + 1, k) / M(k, k);
    M.row(k + 1).tail(n - k - 1) -= l * M.row(k).tail(n - k - 1);
    X.row(k + 1) -= l * X.row(k);
  }
  M.triangularView<Eigen::Upper>().solveInPlace(X);
  return C_.cast<cd>() * X + D_.cast<cd>();
}

double FrequencyEvaluator::sigma_max(double omega) const { return largest_singular_value((*this)({0.0, omega})); }

Eigen::MatrixXcd evaluate(const StateSpace& sys, std::complex<double> s) {
  const Eigen::Index n = sys.states();
  Eigen::MatrixXcd M = -sys.A.cast<std::complex<double>>();
  M.diagonal().array() += s;
  const Eigen::MatrixXcd X = M.partialPivLu().solve(sys.B.cast<std::complex<double>>());
  (void)n;
  return sys.C.cast<std::complex<double>>() * X + sys.D.cast<std::complex<double>>();
}

Eigen::VectorXd singular_values(const StateSpace& sys, double omega) {
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(evaluate(sys, {0.0, omega})).singularValues();
}

double sigma_max(const StateSpace& sys, double omega) { return largest_singular_value(evaluate(sys, {0.0, omega})); }

std::vector<double> log_frequencies(double w_min, double w_max, int n) {
  std::vector<double> w(n);
  const double a = std::log10(w_min), b = std::log10(w_max);
  for (int i = 0; i < n; ++i) w[i] = std::pow(10.0, n == 1 ? a : a + (b - a) * i / (n - 1));
  return w;
}

}  // namespace hfc
