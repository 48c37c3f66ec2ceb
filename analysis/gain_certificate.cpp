#include "analysis/gain_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "synthesis/lapack.hpp"

namespace hfc {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

Eigen::MatrixXd closed_loop(const StateSpace& G, double k) { return G.A - k * G.B * G.C; }

// Real generalised eigenvalues of (P, Q) in (k_low, k_high); sets `singular`
// when some alpha and beta both vanish to rounding (det(P - kQ) = 0 for all k).
void real_pencil_roots(const Eigen::MatrixXd& P, const Eigen::MatrixXd& Q, double k_low, double k_high,
                       std::vector<double>& out, bool& singular) {
  if (P.rows() == 0) return;
  const GeneralisedEigenvalues ge = generalised_eigenvalues(P, Q);
  const double n = static_cast<double>(P.rows());
  const double tol_p = 100 * n * kEps * std::max(P.norm(), 1e-300);
  const double tol_q = 100 * n * kEps * std::max(Q.norm(), 1e-300);
  for (Eigen::Index i = 0; i < ge.alpha.size(); ++i) {
    const double b = ge.beta[i];
    if (std::abs(ge.alpha[i]) <= tol_p && std::abs(b) <= tol_q) {
      singular = true;
      continue;
    }
    if (b == 0) continue;  // infinite eigenvalue
    const std::complex<double> k = ge.alpha[i] / b;
    // A real root of multiplicity two (a locus touching the axis) comes out
    // of QZ as a pair with imaginary parts ~ sqrt(eps) |k|; 1e-4 keeps them.
    // A spurious candidate only splits a piece, so generosity costs nothing.
    if (std::abs(k.imag()) > 1e-4 * std::abs(k)) continue;
    if (k.real() > k_low && k.real() < k_high) out.push_back(k.real());
  }
}

struct Judged {
  double abscissa;
  int rhp;
  bool stable;
};

Judged judge(const Eigen::MatrixXd& Acl) {
  Judged j{-std::numeric_limits<double>::infinity(), 0, true};
  if (Acl.rows() == 0) return j;
  const Eigen::VectorXcd ev = eigenvalues(Acl);
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    j.abscissa = std::max(j.abscissa, ev[i].real());
    if (ev[i].real() > 0) ++j.rhp;
    if (!(ev[i].real() < -kMarginalTolerance * std::max(1.0, std::abs(ev[i])))) j.stable = false;
  }
  return j;
}

// True if A(k) has an eigenvalue on the imaginary axis, to the accuracy a
// crossing gain from QZ carries (the real part moves by |d lambda/dk| dk).
bool has_axis_eigenvalue(const Eigen::MatrixXd& Acl) {
  const Eigen::VectorXcd ev = eigenvalues(Acl);
  const double scale = Acl.norm();
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    if (std::abs(ev[i].real()) <= 1e-6 * std::max(1.0, std::abs(ev[i])) + 1e-8 * scale) return true;
  return false;
}

}  // namespace

bool certifiably_hurwitz(const Eigen::MatrixXd& M) { return judge(M).stable; }

HurwitzCertificate certify_hurwitz(const Eigen::MatrixXd& M) {
  if (M.rows() != M.cols()) throw DesignError("Hurwitz certificate: the matrix must be square");
  const Eigen::Index n = M.rows();
  if (n > 40) throw DesignError("Hurwitz certificate: n = " + std::to_string(n) + " > 40 is beyond the dense Lyapunov check");
  HurwitzCertificate h;
  const Judged j = judge(M);
  h.abscissa = j.abscissa;
  h.by_eigenvalues = j.stable;
  if (n == 0) {
    h.by_lyapunov = true;
    return h;
  }
  // (I (x) M' + M' (x) I) vec X = -vec I, column-major vec.
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n), Mt = M.transpose();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) {
      if (Mt(a, b) != 0) K.block(a * n, b * n, n, n).diagonal().array() += Mt(a, b);  // M' (x) I
      if (a == b) K.block(a * n, b * n, n, n) += Mt;                                  // I (x) M'
    }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
  h.lyapunov_min_eigenvalue = std::numeric_limits<double>::quiet_NaN();
  if (!lu.isInvertible()) return h;
  const Eigen::VectorXd x = lu.solve(-Eigen::Map<const Eigen::VectorXd>(I.data(), n * n));
  Eigen::MatrixXd X = Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n);
  X = 0.5 * (X + X.transpose()).eval();
  const double residual = (Mt * X + X * M + I).norm();
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(X, Eigen::EigenvaluesOnly).eigenvalues()(0);
  h.lyapunov_min_eigenvalue = lmin;
  // X > 0 by a margin above rounding: lambda_min(X) > 1e-12 ||X||, and the
  // solve is accurate (a residual near 1 means a near-singular operator).
  h.by_lyapunov = std::isfinite(lmin) && lmin > 1e-12 * X.norm() && residual <= 1e-6 * std::max(1.0, X.norm() * M.norm());
  return h;
}

std::string HurwitzCertificate::text() const {
  std::ostringstream o;
  o << "max Re eig = " << abscissa << " (" << (by_eigenvalues ? "stable" : "not stable") << "), Lyapunov X "
    << (by_lyapunov ? "> 0" : "not > 0") << " (lambda_min(X) = " << lyapunov_min_eigenvalue << ")";
  return o.str();
}

Eigen::MatrixXd bialternate_sum(const Eigen::MatrixXd& M) {
  const Eigen::Index n = M.rows();
  const Eigen::Index m = n * (n - 1) / 2;
  // Basis e_p ^ e_q with p > q, numbered row by row: (1,0), (2,0), (2,1), ...
  auto idx = [](Eigen::Index p, Eigen::Index q) { return p * (p - 1) / 2 + q; };
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index r = 1; r < n; ++r)
    for (Eigen::Index s = 0; s < r; ++s) {
      const Eigen::Index col = idx(r, s);
      // M(e_r ^ e_s) = (M e_r) ^ e_s + e_r ^ (M e_s)
      for (Eigen::Index p = 0; p < n; ++p) {
        if (p > s) L(idx(p, s), col) += M(p, r);
        if (p < s) L(idx(s, p), col) -= M(p, r);
        if (r > p) L(idx(r, p), col) += M(p, s);
        if (r < p) L(idx(p, r), col) -= M(p, s);
      }
    }
  return L;
}

std::string interval_set_text(const std::vector<std::pair<double, double>>& intervals, double k_max) {
  if (intervals.empty()) return "empty";
  std::ostringstream o;
  for (std::size_t i = 0; i < intervals.size(); ++i)
    o << (i ? " U " : "") << "(" << intervals[i].first << ", " << intervals[i].second
      << (intervals[i].second >= k_max ? "]" : ")");
  return o.str();
}

std::vector<std::pair<double, double>> GainCertificate::stable_intervals() const {
  std::vector<std::pair<double, double>> out;
  for (const CertifiedPiece& p : pieces) {
    if (!p.stable) continue;
    if (!out.empty() && out.back().second == p.low &&
        std::find(boundaries.begin(), boundaries.end(), p.low) == boundaries.end())
      out.back().second = p.high;  // a spurious candidate between two stable pieces
    else
      out.emplace_back(p.low, p.high);
  }
  return out;
}

std::string GainCertificate::stabilising_set() const { return interval_set_text(stable_intervals(), k_max); }

bool GainCertificate::stable_at(double k) const {
  for (const auto& [lo, hi] : stable_intervals())
    if (k > lo && (k < hi || (k == hi && hi == k_max))) return true;
  return false;
}

GainCertificate eigenvalue_gain_certificate(const StateSpace& G, double k_max) {
  G.check_dimensions("gain certificate");
  if (G.inputs() != G.outputs()) throw DesignError("gain certificate: G must be square");
  if (!(k_max > 0) || !std::isfinite(k_max)) throw DesignError("gain certificate: k_max must be finite and > 0");
  if (G.D.size() && G.D.cwiseAbs().maxCoeff() != 0)
    throw DesignError("gain certificate: D must be zero (a strictly proper loop: A(k) = A - k B C is then affine in k)");
  GainCertificate c;
  c.k_max = k_max;
  const Eigen::MatrixXd BC = G.B * G.C;
  // Candidates within 1e-12 k_max of 0 are the open-loop poles at the origin
  // (k = 0 itself); the first piece (0, c1) is judged inside, away from them.
  const double k_floor = 1e-12 * k_max, k_ceil = k_max * (1 - 1e-12);
  real_pencil_roots(G.A, BC, k_floor, k_ceil, c.candidate_gains, c.singular_pencil);
  if (G.states() >= 2)
    real_pencil_roots(bialternate_sum(G.A), bialternate_sum(BC), k_floor, k_ceil, c.candidate_gains,
                      c.singular_pencil);
  std::sort(c.candidate_gains.begin(), c.candidate_gains.end());
  c.candidate_gains.erase(std::unique(c.candidate_gains.begin(), c.candidate_gains.end(),
                                      [](double a, double b) { return b - a <= 1e-12 * b; }),
                          c.candidate_gains.end());

  if (c.singular_pencil) {
    // Two eigenvalues sum to zero (or one is zero) for every k: a pair on the
    // axis or one in the right half plane, so no k stabilises. Confirmed on a
    // log grid: one stable sample would contradict it.
    CertifiedPiece p{0, k_max, k_max, 0, 0, false};
    for (int q = 0; q <= 40; ++q) {
      const double k = k_max * std::pow(1e-6, 1 - q / 40.0);
      const Judged j = judge(closed_loop(G, k));
      if (j.stable) {
        c.failure = "a pencil is singular (no k should stabilise), yet k = " + std::to_string(k) + " does";
        return c;
      }
      p.closed_loop_abscissa = std::max(p.closed_loop_abscissa, j.abscissa);
    }
    c.pieces.push_back(p);
    c.valid = true;
    return c;
  }

  std::vector<double> edges{0.0};
  edges.insert(edges.end(), c.candidate_gains.begin(), c.candidate_gains.end());
  edges.push_back(k_max);
  for (std::size_t e = 0; e + 1 < edges.size(); ++e) {
    CertifiedPiece p;
    p.low = edges[e];
    p.high = edges[e + 1];
    // Three samples inside (quartiles; geometric where low > 0): stability is
    // constant on a piece, so disagreement means a candidate was missed.
    std::vector<double> ks;
    for (double f : {0.5, 0.25, 0.75})
      ks.push_back(p.low > 0 ? p.low * std::pow(p.high / p.low, f) : f * p.high);
    if (e + 2 == edges.size()) ks.push_back(k_max);  // the closed end
    p.sample_k = ks[0];
    for (std::size_t q = 0; q < ks.size(); ++q) {
      const Judged j = judge(closed_loop(G, ks[q]));
      if (q == 0) {
        p.closed_loop_abscissa = j.abscissa;
        p.closed_loop_rhp = j.rhp;
        p.stable = j.stable;
      } else if (j.stable != p.stable) {
        std::ostringstream o;
        o << "the verdict changes inside (" << p.low << ", " << p.high << "): k = " << ks[0] << " is "
          << (p.stable ? "stable" : "not stable") << ", k = " << ks[q] << " is " << (j.stable ? "stable" : "not stable")
          << " (a crossing gain was missed)";
        c.failure = o.str();
        return c;
      }
    }
    c.pieces.push_back(p);
  }
  for (std::size_t i = 1; i < c.pieces.size(); ++i) {
    const double kb = c.pieces[i].low;
    if (c.pieces[i].stable == c.pieces[i - 1].stable) {
      // Between two stable pieces, a candidate with an axis eigenvalue is an
      // isolated marginal gain (an eigenvalue touching the axis): excluded.
      if (c.pieces[i].stable && has_axis_eigenvalue(closed_loop(G, kb))) c.boundaries.push_back(kb);
      continue;
    }
    c.boundaries.push_back(kb);
    if (!has_axis_eigenvalue(closed_loop(G, kb))) {
      std::ostringstream o;
      o << "the verdict changes at k = " << kb << " but A(k) has no eigenvalue on the imaginary axis there";
      c.failure = o.str();
      return c;
    }
  }
  c.valid = true;
  return c;
}

}  // namespace hfc
