#include "synthesis/hamiltonian_eigenvalues.hpp"

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
void dhseqr_(const char* job, const char* compz, const int* n, const int* ilo, const int* ihi, double* h, const int* ldh, double* wr,
             double* wi, double* z, const int* ldz, double* work, const int* lwork, int* info, std::size_t, std::size_t);
}

namespace hfc {
namespace {

// Householder vector v (v(0) = 1) and tau with (I - tau v v') x = beta e_1.
double householder(Eigen::Ref<Eigen::VectorXd> v, const Eigen::Ref<const Eigen::VectorXd>& x) {
  const double alpha = x(0), sigma = x.tail(x.size() - 1).squaredNorm();
  v = x;
  v(0) = 1;
  if (sigma == 0) return 0;
  const double norm = std::sqrt(alpha * alpha + sigma), beta = alpha <= 0 ? alpha - norm : -sigma / (alpha + norm);
  v.tail(x.size() - 1) /= beta;
  return 2 * beta * beta / (sigma + beta * beta);
}

// N <- E N E with E = diag(H, H), H = I - tau v v' acting on indices k..n-1 of each half.
void apply_symplectic_householder(Eigen::MatrixXd& N, Eigen::Index n, Eigen::Index k, const Eigen::VectorXd& v, double tau) {
  if (tau == 0) return;
  const Eigen::Index len = n - k;
  for (Eigen::Index half : {Eigen::Index(0), n}) {
    auto rows = N.middleRows(half + k, len);
    const Eigen::RowVectorXd w = v.transpose() * rows;
    rows.noalias() -= tau * v * w;
  }
  for (Eigen::Index half : {Eigen::Index(0), n}) {
    auto cols = N.middleCols(half + k, len);
    const Eigen::VectorXd w = cols * v;
    cols.noalias() -= tau * w * v.transpose();
  }
}

}  // namespace

Eigen::MatrixXd skew_hamiltonian_hessenberg(Eigen::MatrixXd N, double* residual_q) {
  const Eigen::Index n2 = N.rows();
  if (N.cols() != n2 || n2 % 2) throw std::invalid_argument("skew_hamiltonian_hessenberg: N must be 2n x 2n");
  const Eigen::Index n = n2 / 2;
  Eigen::VectorXd v(n);
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    const Eigen::Index k = j + 1, len = n - k;
    // 1. Q(k:n, j) -> multiple of e_1 by diag(H, H).
    auto vq = v.head(len);
    double tau = householder(vq, N.col(j).segment(n + k, len));
    apply_symplectic_householder(N, n, k, vq, tau);
    // 2. Q(k, j) -> 0 by a Givens rotation in the (k, n + k) plane (symplectic).
    const double a = N(k, j), b = N(n + k, j), r = std::hypot(a, b);
    if (b != 0 && r > 0) {
      const double c = a / r, s = b / r;
      const Eigen::RowVectorXd top = N.row(k), bottom = N.row(n + k);
      N.row(k) = c * top + s * bottom;
      N.row(n + k) = -s * top + c * bottom;
      const Eigen::VectorXd left = N.col(k), right = N.col(n + k);
      N.col(k) = c * left + s * right;
      N.col(n + k) = -s * left + c * right;
    }
    // 3. A(k:n, j) -> multiple of e_1 by diag(H, H): W becomes Hessenberg in column j.
    auto va = v.head(len);
    tau = householder(va, N.col(j).segment(k, len));
    apply_symplectic_householder(N, n, k, va, tau);
  }
  if (residual_q) *residual_q = n ? N.bottomLeftCorner(n, n).cwiseAbs().maxCoeff() : 0.0;
  Eigen::MatrixXd W = N.topLeftCorner(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = j + 2; i < n; ++i) W(i, j) = 0;  // rounding below the subdiagonal
  return W;
}

Eigen::VectorXcd hamiltonian_squared_eigenvalues(const Eigen::MatrixXd& M) {
  Eigen::MatrixXd W = skew_hamiltonian_hessenberg(M * M);
  const int n = static_cast<int>(W.rows()), one = 1;
  Eigen::VectorXcd mu(n);
  if (n == 0) return mu;
  std::vector<double> wr(n), wi(n), work(std::max(1, 11 * n));
  const int lwork = static_cast<int>(work.size());
  int info = 0;
  double dummy = 0;
  dhseqr_("E", "N", &n, &one, &n, W.data(), &n, wr.data(), wi.data(), &dummy, &one, work.data(), &lwork, &info, 1, 1);
  if (info != 0) throw std::runtime_error("dhseqr failed (info = " + std::to_string(info) + ")");
  for (int i = 0; i < n; ++i) mu[i] = {wr[i], wi[i]};
  return mu;
}

}  // namespace hfc
