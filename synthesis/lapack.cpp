#include "synthesis/lapack.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
using lapack_select2 = int (*)(const double*, const double*);
void dgees_(const char* jobvs, const char* sort, lapack_select2 select, const int* n, double* a,
            const int* lda, int* sdim, double* wr, double* wi, double* vs, const int* ldvs,
            double* work, const int* lwork, int* bwork, int* info, std::size_t, std::size_t);
void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda, double* wr,
            double* wi, double* vl, const int* ldvl, double* vr, const int* ldvr, double* work,
            const int* lwork, int* info, std::size_t, std::size_t);
void dggev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda, double* b,
            const int* ldb, double* alphar, double* alphai, double* beta, double* vl, const int* ldvl,
            double* vr, const int* ldvr, double* work, const int* lwork, int* info, std::size_t, std::size_t);
}

namespace hfc {
namespace {
int select_open_left_half_plane(const double* wr, const double* /*wi*/) { return *wr < 0.0 ? 1 : 0; }
}  // namespace

OrderedSchur ordered_real_schur(Eigen::MatrixXd M) {
  const int n = static_cast<int>(M.rows());
  OrderedSchur out;
  out.T = std::move(M);
  out.U.resize(n, n);
  // One buffer for wr, wi and the workspace: enough for dgehrd's blocked code
  // (block size 32) without a workspace query, which would cost a second call.
  int lwork = std::max(1, 34 * n);
  std::vector<double> buffer(static_cast<std::size_t>(2 * n + lwork));
  double* wr = buffer.data();
  double* wi = wr + n;
  std::vector<int> bwork(n);
  int sdim = 0, info = 0;
  Eigen::MatrixXd copy;
  if (n > 64) copy = out.T;  // kept for the retry below (the small Hamiltonians of the designs never need it)
  dgees_("V", "S", select_open_left_half_plane, &n, out.T.data(), &n, &sdim, wr, wi,
         out.U.data(), &n, wi + n, &lwork, bwork.data(), &info, 1, 1);
  if (info == n + 1 && n > 64) {
    // The reordering failed to swap two close eigenvalues. dgees with the
    // workspace of SB02MD (8 n^2) takes other blocking paths in the QR
    // sweeps, and on CAREX 4.4 (n = 421) that Schur form reorders; measured.
    lwork = std::max(lwork, 8 * n * n);
    buffer.assign(static_cast<std::size_t>(2 * n + lwork), 0.0);
    wr = buffer.data();
    wi = wr + n;
    out.T = copy;
    dgees_("V", "S", select_open_left_half_plane, &n, out.T.data(), &n, &sdim, wr, wi,
           out.U.data(), &n, wi + n, &lwork, bwork.data(), &info, 1, 1);
  }
  // info == n+2: rounding changed an eigenvalue's side during reordering; the
  // caller checks the distance of the spectrum to the imaginary axis anyway.
  if (info != 0 && info != n + 2)
    throw std::runtime_error("dgees failed with info=" + std::to_string(info));
  out.stable_count = sdim;
  out.eigenvalues.resize(n);
  for (int i = 0; i < n; ++i) out.eigenvalues[i] = {wr[i], wi[i]};
  return out;
}

Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& M) {
  const int n = static_cast<int>(M.rows());
  Eigen::MatrixXd a = M;
  // One buffer for wr, wi and a workspace large enough for dgehrd's blocked
  // code (block size 32), so no workspace query: the query was a second
  // dgeev call, measured at ~10 % of the time for n <= 11.
  int lwork = std::max(1, 34 * n);
  std::vector<double> buffer(static_cast<std::size_t>(2 * n + lwork));
  double* wr = buffer.data();
  double* wi = wr + n;
  int info = 0, one = 1;
  double dummy = 0;
  dgeev_("N", "N", &n, a.data(), &n, wr, wi, &dummy, &one, &dummy, &one, wi + n, &lwork, &info, 1, 1);
  if (info != 0) throw std::runtime_error("dgeev failed with info=" + std::to_string(info));
  Eigen::VectorXcd ev(n);
  for (int i = 0; i < n; ++i) ev[i] = {wr[i], wi[i]};
  return ev;
}

GeneralisedEigenvalues generalised_eigenvalues(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Q) {
  if (P.rows() != P.cols() || Q.rows() != P.rows() || Q.cols() != P.cols())
    throw std::invalid_argument("generalised_eigenvalues: P and Q must be square and of one size");
  const int n = static_cast<int>(P.rows());
  GeneralisedEigenvalues out;
  out.alpha.resize(n);
  out.beta.resize(n);
  if (n == 0) return out;
  Eigen::MatrixXd a = P, b = Q;
  std::vector<double> ar(n), ai(n);
  int info = 0, lwork = -1, one = 1;
  double query = 0, dummy = 0;
  dggev_("N", "N", &n, a.data(), &n, b.data(), &n, ar.data(), ai.data(), out.beta.data(), &dummy, &one, &dummy,
         &one, &query, &lwork, &info, 1, 1);
  lwork = std::max(static_cast<int>(query), 8 * n);
  std::vector<double> work(lwork);
  dggev_("N", "N", &n, a.data(), &n, b.data(), &n, ar.data(), ai.data(), out.beta.data(), &dummy, &one, &dummy,
         &one, work.data(), &lwork, &info, 1, 1);
  // info > 0 is a QZ failure (no convergence): reported, never a partial answer.
  if (info != 0) throw std::runtime_error("dggev failed with info=" + std::to_string(info));
  for (int i = 0; i < n; ++i) out.alpha[i] = {ar[i], ai[i]};
  return out;
}

}  // namespace hfc
