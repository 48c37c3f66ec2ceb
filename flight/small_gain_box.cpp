#include "flight/small_gain_box.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>
#include <limits>

namespace hfc::flight {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool hurwitz(const Eigen::MatrixXd& A) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  return es.info() == Eigen::Success && (A.rows() == 0 || es.eigenvalues().real().maxCoeff() < 0);
}

// sigma_max(C (jw I - A)^-1 B)
double gain_at(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C, double w) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXcd M = std::complex<double>(0, w) * Eigen::MatrixXcd::Identity(n, n) - A.cast<std::complex<double>>();
  const Eigen::MatrixXcd G = C.cast<std::complex<double>>() * M.partialPivLu().solve(B.cast<std::complex<double>>());
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(0);
}

// Does the Hamiltonian at level g have an eigenvalue on (or within 1e-7 relative of) the imaginary axis?
bool axis_eigenvalue(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C, double g) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, B * B.transpose() / g, -C.transpose() * C / g, -A.transpose();
  const Eigen::EigenSolver<Eigen::MatrixXd> es(H, false);
  if (es.info() != Eigen::Success) return true;  // undecided: treated as "not below", which only raises the bound
  const double scale = 1 + H.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i)
    if (std::abs(es.eigenvalues()(i).real()) <= 1e-7 * std::max(scale, std::abs(es.eigenvalues()(i)))) return true;
  return false;
}

}  // namespace

double hinf_norm_upper_bound(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || B.rows() != n || C.cols() != n || n == 0 || B.cols() == 0 || C.rows() == 0 || !A.allFinite() ||
      !B.allFinite() || !C.allFinite() || !hurwitz(A))
    return kInf;
  // Lower bound: the largest gain on a log grid spanning the poles' magnitudes (and DC).
  const Eigen::VectorXcd poles = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  const double w_lo = 1e-3 * std::max(1e-6, poles.cwiseAbs().minCoeff()), w_hi = 1e3 * std::max(1e-6, poles.cwiseAbs().maxCoeff());
  double lo = gain_at(A, B, C, 0);
  constexpr int kGrid = 200;
  for (int k = 0; k <= kGrid; ++k) lo = std::max(lo, gain_at(A, B, C, w_lo * std::pow(w_hi / w_lo, static_cast<double>(k) / kGrid)));
  for (Eigen::Index i = 0; i < poles.size(); ++i) lo = std::max(lo, gain_at(A, B, C, std::abs(poles(i).imag())));
  if (!(lo > 0)) return 0;  // G = 0 at every frequency sampled; then C (sI - A)^-1 B is zero (its Markov parameters vanish)
  double hi = 2 * lo;
  for (int k = 0; axis_eigenvalue(A, B, C, hi); ++k) {
    if (k == 40) return kInf;  // 2^40 x the lower bound and still on the axis: refuse to bound it
    hi *= 2;
  }
  for (int k = 0; k < 100 && hi - lo > 1e-7 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (axis_eigenvalue(A, B, C, mid) ? lo : hi) = mid;
  }
  return hi;
}

SmallGainBox small_gain_box(const Eigen::MatrixXd& A_cl, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                            const Eigen::MatrixXd& G, double k_c) {
  SmallGainBox box;
  const Eigen::Index n = A_cl.rows(), p = C.rows();
  if (A_cl.cols() != n || B.rows() != n || C.cols() != n || G.rows() != B.cols() || G.cols() != p || !(k_c > 0)) {
    box.g22_norm = kInf;
    return box;
  }
  // G22 from a deviation input d (added to the velocity reference) to -p, the loop closed with k_c I:
  // x' = A_cl x + B G (d - k_c p), p' = C x.
  Eigen::MatrixXd A22 = Eigen::MatrixXd::Zero(n + p, n + p), B22 = Eigen::MatrixXd::Zero(n + p, p), C22 = Eigen::MatrixXd::Zero(p, n + p);
  A22.topLeftCorner(n, n) = A_cl;
  A22.topRightCorner(n, p) = -k_c * B * G;
  A22.bottomLeftCorner(p, n) = C;
  B22.topRows(n) = B * G;
  C22.rightCols(p) = -Eigen::MatrixXd::Identity(p, p);
  box.nominal_stable = hurwitz(A22);
  box.g22_norm = box.nominal_stable ? hinf_norm_upper_bound(A22, B22, C22) : kInf;
  box.radius = 1 / box.g22_norm;
  return box;
}

}  // namespace hfc::flight
