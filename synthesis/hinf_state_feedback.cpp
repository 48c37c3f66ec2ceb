#include "synthesis/hinf_state_feedback.hpp"

#include <cmath>
#include <sstream>

#include "synthesis/lapack.hpp"
#include "synthesis/state_space.hpp"

namespace hfc {
namespace {

// PBH rank test: rank [M - lambda I ; N] (or [M - lambda I, N]) == n.
bool pbh_full_rank(const Eigen::MatrixXd& M, const Eigen::MatrixXd& N, std::complex<double> lambda,
                   bool stack_rows, double tolerance) {
  const Eigen::Index n = M.rows();
  const Eigen::MatrixXcd shifted = M.cast<std::complex<double>>() -
                                   lambda * Eigen::MatrixXcd::Identity(n, n);
  Eigen::MatrixXcd K;
  if (stack_rows) {
    K.resize(n + N.rows(), n);
    K << shifted, N.cast<std::complex<double>>();
  } else {
    K.resize(n, n + N.cols());
    K << shifted, N.cast<std::complex<double>>();
  }
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(K).singularValues();
  const double scale = std::max({1.0, M.norm(), N.norm()});
  return sv.size() >= n && sv[n - 1] > tolerance * scale;
}

struct Reduced {  // (2.17) rewritten as  At'P + P At + Qt - P (Sb - E E'/g^2) P = 0
  Eigen::MatrixXd At, Qt, Sb, EEt, RinvBt, RinvDtC;
};

Reduced reduce(const HinfProblem& p) {
  const Eigen::MatrixXd R = p.D.transpose() * p.D;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(R);
  Reduced r;
  r.RinvBt = ldlt.solve(p.B.transpose());
  r.RinvDtC = ldlt.solve(p.D.transpose() * p.C);
  r.At = p.A - p.B * r.RinvDtC;
  r.Qt = p.C.transpose() * p.C - p.C.transpose() * p.D * r.RinvDtC;
  r.Qt = 0.5 * (r.Qt + r.Qt.transpose()).eval();
  r.Sb = p.B * r.RinvBt;
  r.Sb = 0.5 * (r.Sb + r.Sb.transpose()).eval();
  r.EEt = p.E * p.E.transpose();
  return r;
}

AreSolution solve_reduced(const Reduced& r, const HinfProblem& p, double gamma, const AreOptions& o) {
  AreSolution s = solve_hamiltonian_are(r.At, r.Sb - r.EEt / (gamma * gamma), r.Qt, o);
  if (s.solved) {
    const Eigen::MatrixXd F = -(r.RinvDtC + r.RinvBt * s.P);
    if (!is_hurwitz(p.A + p.B * F)) {
      s.solved = false;
      s.failure = "A + B F is not Hurwitz";
    }
  }
  return s;
}

}  // namespace

void HinfProblem::check_dimensions(const std::string& what) const {
  const auto n = A.rows();
  auto fail = [&](const std::string& m) { throw DesignError(what + ": " + m); };
  if (A.cols() != n) fail("A must be square");
  if (B.rows() != n) fail("B must have as many rows as A (" + std::to_string(n) + ")");
  if (E.rows() != n) fail("E must have as many rows as A (" + std::to_string(n) + ")");
  if (C.cols() != n) fail("C_12 must have as many columns as A has rows (" + std::to_string(n) + ")");
  if (D.rows() != C.rows()) fail("D_12 must have as many rows as C_12 (" + std::to_string(C.rows()) + ")");
  if (D.cols() != B.cols()) fail("D_12 must have as many columns as B (" + std::to_string(B.cols()) + ")");
}

RegularityCheck check_regular_problem(const HinfProblem& p, double tolerance) {
  p.check_dimensions("H-infinity problem");
  RegularityCheck c;
  const Eigen::MatrixXd R = p.D.transpose() * p.D;
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(R).singularValues();
  c.dtd_rcond = sv.size() && sv[0] > 0 ? sv[sv.size() - 1] / sv[0] : 0.0;
  c.dtd_full_rank = c.dtd_rcond > 1e-12;
  if (!c.dtd_full_rank) {
    std::ostringstream m;
    m << "D_12'D_12 is singular (reciprocal condition " << c.dtd_rcond
      << "): every control input must be weighted in the controlled output h";
    c.violations.push_back(m.str());
  }

  c.stabilisable = true;
  const Eigen::VectorXcd ev = eigenvalues(p.A);
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    if (ev[i].real() < -tolerance * std::max(1.0, std::abs(ev[i]))) continue;
    if (!pbh_full_rank(p.A, p.B, ev[i], false, tolerance)) {
      c.stabilisable = false;
      std::ostringstream m;
      m << "(A, B) is not stabilisable: the mode at " << ev[i].real() << (ev[i].imag() < 0 ? "" : "+")
        << ev[i].imag() << "j is not in the open left half plane and cannot be moved by u";
      c.violations.push_back(m.str());
    }
  }

  // With D full column rank, the invariant zeros of (A, B, C, D) are the
  // unobservable modes of (A - B R^-1 D'C, (I - D R^-1 D') C).
  c.no_imaginary_axis_zeros = true;
  if (c.dtd_full_rank) {
    const Eigen::MatrixXd RinvDt = R.ldlt().solve(p.D.transpose());
    const Eigen::MatrixXd At = p.A - p.B * RinvDt * p.C;
    const Eigen::MatrixXd Ct =
        (Eigen::MatrixXd::Identity(p.D.rows(), p.D.rows()) - p.D * RinvDt) * p.C;
    const Eigen::VectorXcd z = eigenvalues(At);
    for (Eigen::Index i = 0; i < z.size(); ++i) {
      if (std::abs(z[i].real()) > tolerance * std::max(1.0, std::abs(z[i]))) continue;
      if (!pbh_full_rank(At, Ct, z[i], true, tolerance)) {
        c.no_imaginary_axis_zeros = false;
        std::ostringstream m;
        m << "(A, B, C_12, D_12) has an invariant zero on the imaginary axis at " << z[i].real()
          << (z[i].imag() < 0 ? "" : "+") << z[i].imag()
          << "j: the state there is invisible in h, so the problem is singular";
        c.violations.push_back(m.str());
      }
    }
  }
  return c;
}

AreSolution solve_hinf_are(const HinfProblem& p, double gamma, const AreOptions& options) {
  return solve_reduced(reduce(p), p, gamma, options);
}

Eigen::MatrixXd hinf_gain(const HinfProblem& p, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd R = p.D.transpose() * p.D;
  return -R.ldlt().solve(p.D.transpose() * p.C + p.B.transpose() * P);
}

HinfDesign design_hinf_state_feedback(const HinfProblem& p, const GammaSearchOptions& o) {
  const RegularityCheck reg = check_regular_problem(p);
  if (!reg.regular()) {
    std::string m = "the H-infinity problem is not regular:";
    for (const auto& v : reg.violations) m += "\n  - " + v;
    throw DesignError(m);
  }
  if (!(o.upper_bound > 0) || !std::isfinite(o.upper_bound))
    throw DesignError("gamma search: upper_bound must be a positive finite number");
  if (!(o.relative_tolerance > 0 && o.relative_tolerance < 1))
    throw DesignError("gamma search: relative_tolerance must lie in (0, 1)");
  if (!(o.margin >= 0) || !std::isfinite(o.margin) || !(o.relative_margin >= 0) || !std::isfinite(o.relative_margin) ||
      !(o.margin > 0 || o.relative_margin > 0))
    throw DesignError("gamma search: margin or relative_margin must be positive (the gain is never computed at the bisection edge)");

  const Reduced r = reduce(p);
  const AreSolution at_top = solve_reduced(r, p, o.upper_bound, o.are);
  if (!at_top.solved)
    throw DesignError("no feasible gamma below the search bound " + std::to_string(o.upper_bound) +
                      ": at the bound, " + at_top.failure);

  HinfDesign d;
  double low = 0.0, high = o.upper_bound;
  const double floor = o.upper_bound * 1e-12;  // below this gamma_star is reported as 0-resolution
  int it = 0;
  const AreOptions& step = o.are;  // every step is checked as the final solve is (residual, A - S P Hurwitz)
  for (; it < o.max_iterations && (high - low) > o.relative_tolerance * high && high > floor; ++it) {
    const double mid = low > 0 ? std::sqrt(low * high) : 0.5 * high;
    if (solve_reduced(r, p, mid, step).solved)
      high = mid;
    else
      low = mid;
    if (o.progress) o.progress(it + 1, low, high);
  }
  if ((high - low) > o.relative_tolerance * high && high > floor)
    throw DesignError("gamma search did not reach the relative tolerance in " +
                      std::to_string(o.max_iterations) + " iterations");
  d.gamma_low = low;
  d.gamma_high = high;
  d.gamma_star = high;
  d.iterations = it;
  d.gamma = d.gamma_star + std::max(o.margin, o.relative_margin * d.gamma_star);

  const AreSolution s = solve_reduced(r, p, d.gamma, o.are);
  if (!s.solved)
    throw DesignError("the Riccati equation (2.17) has no stabilising solution at the design gamma " +
                      std::to_string(d.gamma) + ": " + s.failure);
  d.P = s.P;
  d.F = -(r.RinvDtC + r.RinvBt * s.P);
  d.relative_residual = s.relative_residual;
  d.min_eigenvalue_P = s.min_eigenvalue();
  d.closed_loop_poles = eigenvalues(p.A + p.B * d.F);
  d.spectral_abscissa = d.closed_loop_poles.real().maxCoeff();
  return d;
}

}  // namespace hfc
