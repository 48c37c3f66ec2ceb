#include "analysis/frequency_response.hpp"

#include <cmath>

namespace hfc {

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

double sigma_max(const StateSpace& sys, double omega) {
  const Eigen::MatrixXcd g = evaluate(sys, {0.0, omega});
  if (g.rows() == 1 || g.cols() == 1) return g.norm();
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(g).singularValues()[0];
}

std::vector<double> log_frequencies(double w_min, double w_max, int n) {
  std::vector<double> w(n);
  const double a = std::log10(w_min), b = std::log10(w_max);
  for (int i = 0; i < n; ++i) w[i] = std::pow(10.0, n == 1 ? a : a + (b - a) * i / (n - 1));
  return w;
}

}  // namespace hfc
