#pragma once
// SLICOT (Debian libslicot-dev) as an independent oracle for tests and
// benchmarks: SB02MD (Riccati, Schur method) and AB13DD (L-infinity norm).
#include <Eigen/Dense>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
void sb02md_(const char* dico, const char* hinv, const char* uplo, const char* scal, const char* sort,
             const int* n, double* a, const int* lda, double* g, const int* ldg, double* q, const int* ldq,
             double* rcond, double* wr, double* wi, double* s, const int* lds, double* u, const int* ldu,
             int* iwork, double* dwork, const int* ldwork, int* bwork, int* info, std::size_t, std::size_t,
             std::size_t, std::size_t, std::size_t);
void ab13dd_(const char* dico, const char* jobe, const char* equil, const char* jobd, const int* n, const int* m,
             const int* p, double* fpeak, double* a, const int* lda, double* e, const int* lde, double* b,
             const int* ldb, double* c, const int* ldc, double* d, const int* ldd, double* gpeak,
             const double* tol, int* iwork, double* dwork, const int* ldwork, void* cwork, const int* lcwork,
             int* info, std::size_t, std::size_t, std::size_t, std::size_t);
}

namespace hfc::oracle {

/// X with Q + A'X + XA - XGX = 0 (SB02MD, continuous time, Schur method, no scaling).
inline Eigen::MatrixXd slicot_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q) {
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXd a = A, g = G, q = Q, s(2 * n, 2 * n), u(2 * n, 2 * n);
  std::vector<double> wr(2 * n), wi(2 * n), dwork(std::max(2, 6 * n) + 8 * n * n);
  std::vector<int> iwork(2 * n), bwork(2 * n);
  const int ldwork = static_cast<int>(dwork.size()), n2 = 2 * n;
  double rcond = 0;
  int info = 0;
  sb02md_("C", "D", "U", "N", "S", &n, a.data(), &n, g.data(), &n, q.data(), &n, &rcond, wr.data(), wi.data(),
          s.data(), &n2, u.data(), &n2, iwork.data(), dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1);
  if (info != 0) throw std::runtime_error("SB02MD failed, info = " + std::to_string(info));
  Eigen::MatrixXd X = q.selfadjointView<Eigen::Upper>();
  return X;
}

struct SlicotNorm {
  double value, peak_frequency;
};

/// L-infinity norm of (A, B, C, D) (AB13DD, continuous, no E, with D).
inline SlicotNorm slicot_linf_norm(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C,
                                   const Eigen::MatrixXd& D, double tol = 1e-10) {
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(B.cols()), p = static_cast<int>(C.rows());
  Eigen::MatrixXd a = A, b = B, c = C, d = D, e = Eigen::MatrixXd::Identity(n, n);
  double fpeak[2] = {0, 1}, gpeak[2] = {0, 0};
  const int ldwork = 15 * n * n + p * p + m * m + (6 * n + 3) * (p + m) + 4 * p * m + n * m + 22 * n + 7 * std::min(p, m) + 1000;
  const int lcwork = (n + m) * (n + p) + 2 * std::min(p, m) + std::max(p, m) + 100;
  std::vector<double> dwork(ldwork);
  std::vector<std::complex<double>> cwork(lcwork);
  std::vector<int> iwork(n + 1);
  int info = 0;
  const int lda = std::max(1, n), ldc = std::max(1, p);
  ab13dd_("C", "I", "N", "D", &n, &m, &p, fpeak, a.data(), &lda, e.data(), &lda, b.data(), &lda, c.data(), &ldc,
          d.data(), &ldc, gpeak, &tol, iwork.data(), dwork.data(), &ldwork, cwork.data(), &lcwork, &info, 1, 1, 1, 1);
  if (info != 0) throw std::runtime_error("AB13DD failed, info = " + std::to_string(info));
  return {gpeak[0] / gpeak[1], fpeak[1] == 0 ? std::numeric_limits<double>::infinity() : fpeak[0] / fpeak[1]};
}

}  // namespace hfc::oracle
