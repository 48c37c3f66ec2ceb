#pragma once
// SLICOT (Debian libslicot-dev) as an independent oracle for tests and
// benchmarks: SB02MD (Riccati, Schur method) and AB13DD (L-infinity norm).
#include <Eigen/Dense>
#include <algorithm>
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
void bb01ad_(const char* def, int* nr, double* dpar, int* ipar, int* bpar, char* chpar, int* vec, int* n, int* m,
             int* p, double* a, const int* lda, double* b, const int* ldb, double* c, const int* ldc, double* g,
             const int* ldg, double* q, const int* ldq, double* x, const int* ldx, double* dwork, const int* ldwork,
             int* info, std::size_t, std::size_t);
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

struct SlicotCare {
  int info = 0;       ///< SB02MD's INFO: 0 solved
  double rcond = 0;   ///< its estimate of the reciprocal condition of U11
  Eigen::MatrixXd X;
};

/// SB02MD with the scaling of its SCAL argument: 'G' (general: Q and G
/// balanced in norm) or 'N' (none). Never throws: INFO is returned.
inline SlicotCare slicot_care_scaled(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q,
                                     char scal) {
  const int n = static_cast<int>(A.rows());
  Eigen::MatrixXd a = A, g = G, q = Q, s(2 * n, 2 * n), u(2 * n, 2 * n);
  std::vector<double> wr(2 * n), wi(2 * n), dwork(std::max(2, 6 * n) + 8 * n * n + 64);
  std::vector<int> iwork(2 * n), bwork(2 * n);
  const int ldwork = static_cast<int>(dwork.size()), n2 = 2 * n;
  SlicotCare out;
  const char sc[2] = {scal, 0};
  sb02md_("C", "D", "U", sc, "S", &n, a.data(), &n, g.data(), &n, q.data(), &n, &out.rcond, wr.data(), wi.data(),
          s.data(), &n2, u.data(), &n2, iwork.data(), dwork.data(), &ldwork, bwork.data(), &out.info, 1, 1, 1, 1, 1);
  if (out.info == 0) out.X = q.selfadjointView<Eigen::Upper>();
  return out;
}

/// One CAREX example (BB01AD): the CARE Q + A'X + XA - XGX = 0.
struct CarexExample {
  int info = 0;  ///< BB01AD's INFO (1: data file missing, 2: division by zero for this parameter)
  Eigen::MatrixXd A, G, Q, X;  ///< X empty unless the collection knows the exact solution
  std::string notes;
};

/// Generates example nr1.nr2 with parameters `dpar` (DEF = 'N') or the
/// defaults (use_defaults), `ipar1` for the scalable examples. Example data
/// files are opened from the current working directory (BB01AD's convention).
inline CarexExample carex(int nr1, int nr2, bool use_defaults, const std::vector<double>& dpar_in = {}, int ipar1 = 0) {
  constexpr int kMax = 500;
  int nr[2] = {nr1, nr2}, ipar[4] = {ipar1, 0, 0, 0}, bpar[6] = {1, 1, 1, 1, 1, 1}, vec[9] = {};
  double dpar[7] = {};
  for (std::size_t i = 0; i < dpar_in.size() && i < 7; ++i) dpar[i] = dpar_in[i];
  char chpar[256];
  std::fill(chpar, chpar + 255, ' ');
  chpar[255] = 0;
  int n = kMax, m = 0, p = 0, info = 0;
  const int ld = kMax, ldwork = kMax * kMax;
  std::vector<double> a(ld * ld), b(ld * ld), c(ld * ld), g(ld * ld), q(ld * ld), x(ld * ld), dwork(ldwork);
  bb01ad_(use_defaults ? "D" : "N", nr, dpar, ipar, bpar, chpar, vec, &n, &m, &p, a.data(), &ld, b.data(), &ld,
          c.data(), &ld, g.data(), &ld, q.data(), &ld, x.data(), &ld, dwork.data(), &ldwork, &info, 1, 255);
  CarexExample e;
  e.info = info;
  if (info != 0) return e;
  const Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> A(a.data(), n, n, Eigen::OuterStride<>(ld)),
      G(g.data(), n, n, Eigen::OuterStride<>(ld)), Q(q.data(), n, n, Eigen::OuterStride<>(ld)),
      X(x.data(), n, n, Eigen::OuterStride<>(ld));
  e.A = A;
  // BB01AD fills one triangle of the full-storage G and Q: symmetrise from the lower one.
  e.G = Eigen::MatrixXd(G).selfadjointView<Eigen::Lower>();
  e.Q = Eigen::MatrixXd(Q).selfadjointView<Eigen::Lower>();
  if (vec[8]) e.X = X;
  e.notes = std::string(chpar, 255);
  e.notes.erase(e.notes.find_last_not_of(' ') + 1);
  return e;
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
