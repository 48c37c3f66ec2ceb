#include "analysis/hinf_norm.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/frequency_response.hpp"
#include "synthesis/hamiltonian_eigenvalues.hpp"
#include "synthesis/lapack.hpp"

namespace hfc {
namespace {

// Hamiltonian of Bruinsma & Steinbuch for level g (requires g > sigma_max(D)).
Eigen::MatrixXd level_hamiltonian(const StateSpace& s, double g) {
  const Eigen::Index n = s.states(), m = s.inputs(), p = s.outputs();
  const Eigen::MatrixXd R = s.D.transpose() * s.D - g * g * Eigen::MatrixXd::Identity(m, m);
  const Eigen::MatrixXd S = s.D * s.D.transpose() - g * g * Eigen::MatrixXd::Identity(p, p);
  const Eigen::LDLT<Eigen::MatrixXd> r(R), q(S);
  const Eigen::MatrixXd RiDtC = r.solve(s.D.transpose() * s.C);
  Eigen::MatrixXd M(2 * n, 2 * n);
  M.topLeftCorner(n, n) = s.A - s.B * RiDtC;
  M.topRightCorner(n, n) = -g * s.B * r.solve(s.B.transpose());
  M.bottomLeftCorner(n, n) = g * s.C.transpose() * q.solve(s.C);
  M.bottomRightCorner(n, n) = -(s.A - s.B * RiDtC).transpose();
  return M;
}

}  // namespace

HinfNorm hinf_norm(const StateSpace& sys_in, double tol) {
  sys_in.check_dimensions("hinf_norm");
  // Balanced coordinates: the norm is invariant, the frequency evaluations
  // and Hamiltonians of a badly scaled realisation are not (states scaled by
  // 1e+-4 lost 2e-7 relative and the bracket excluded the true value).
  const StateSpace sys = balanced(sys_in);
  HinfNorm out;
  const Eigen::VectorXcd poles = eigenvalues(sys.A);
  if (poles.size() && poles.real().maxCoeff() >= 0)
    throw DesignError("hinf_norm: the system is not stable (a pole has real part " +
                      std::to_string(poles.real().maxCoeff()) + "), its H-infinity norm is infinite");
  const double sd = sys.D.size() ? Eigen::JacobiSVD<Eigen::MatrixXd>(sys.D).singularValues()[0] : 0.0;

  // Initial lower bound: the direct feedthrough, DC, and the natural frequencies
  // of the most lightly damped poles (Bruinsma & Steinbuch's choice, widened to
  // a few candidates: a better start saves whole Hamiltonian iterations).
  const FrequencyEvaluator G(sys);
  out.lower = sd;
  out.peak_frequency = std::numeric_limits<double>::infinity();
  auto consider = [&](double w) {
    const double v = G.sigma_max(w);
    if (v > out.lower) {
      out.lower = v;
      out.peak_frequency = w;
    }
  };
  consider(0.0);
  std::vector<std::pair<double, double>> damping;  // (|Im p / Re p|, |p|): lightly damped first
  for (Eigen::Index i = 0; i < poles.size(); ++i)
    damping.emplace_back(std::abs(poles[i].imag() / poles[i].real()), std::abs(poles[i]));
  std::sort(damping.begin(), damping.end(), [](auto a, auto b) { return a.first > b.first; });
  for (std::size_t i = 0; i < std::min<std::size_t>(damping.size(), 6); ++i) consider(damping[i].second);
  // A coarse grid over the poles' frequency range: O(n^2 m) a point with the
  // Hessenberg evaluator, so a start close to the peak costs far less than one
  // Hamiltonian eigenvalue problem (O(n^3)) it usually saves.
  if (sys.states() >= 24) {  // below this one eigenvalue problem is cheaper than the grid
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    for (const auto& d : damping) {
      lo = std::min(lo, d.second);
      hi = std::max(hi, d.second);
    }
    for (double w : log_frequencies(std::max(lo, 1e-12) / 10, hi * 10, 40)) consider(w);
  }
  if (sys.states() == 0 || out.lower == 0) {
    out.upper = out.lower;
    if (!std::isfinite(out.peak_frequency)) out.peak_frequency = 0;
    return out;
  }

  for (int it = 0; it < 100; ++it) {
    out.iterations = it + 1;
    const double g = (1 + 2 * tol) * out.lower;
    // Imaginary eigenvalues +-j w of the Hamiltonian are the real mu = -w^2 of
    // its square (Van Loan's square-reduced method: an n x n Hessenberg
    // eigenvalue problem instead of a 2n x 2n one). A simple real mu stays
    // real under rounding, but two crossings close together (a narrow band
    // above the level) are an ill-conditioned pair of mu, which a perturbation
    // delta ~ eps ||N|| can turn into a complex pair with |Im mu| up to about
    // sqrt(delta ||N||) ~ 1e-7 ||N||. Where a pair with Re mu < 0 lies that
    // close to the axis (bound 1e-6 ||M||_F^2 >= 1e-6 ||N||), the level is
    // decided by the backward-stable eigenvalues of the full Hamiltonian instead
    // (LAPACK dgeev), with the same tolerance as before carried over.
    const Eigen::MatrixXd H = level_hamiltonian(sys, g);
    const Eigen::VectorXcd mu = hamiltonian_squared_eigenvalues(H);
    const double doubt = 1e-6 * H.squaredNorm();
    std::vector<double> w;
    bool doubtful = false;
    for (Eigen::Index i = 0; i < mu.size(); ++i) {
      const double size = std::sqrt(std::abs(mu[i]));
      if (mu[i].real() > 0) continue;
      if (std::abs(mu[i].imag()) <= 2e-8 * std::max(1.0, size) * size) w.push_back(std::sqrt(-mu[i].real()));
      else if (std::abs(mu[i].imag()) <= doubt) doubtful = true;
    }
    if (doubtful) {
      ++out.full_eigenvalue_levels;
      w.clear();
      const Eigen::VectorXcd ev = eigenvalues(H);
      for (Eigen::Index i = 0; i < ev.size(); ++i)
        if (std::abs(ev[i].real()) <= 1e-8 * std::max(1.0, std::abs(ev[i])) && ev[i].imag() >= 0) w.push_back(ev[i].imag());
    }
    std::sort(w.begin(), w.end());
    if (w.empty()) {
      out.upper = g;
      break;
    }
    const double before = out.lower;
    if (w.size() == 1) consider(w[0]);
    for (std::size_t i = 0; i + 1 < w.size(); ++i) consider(0.5 * (w[i] + w[i + 1]));
    // No midpoint above the level: the crossings were touching points (or
    // round-off); the level itself bounds the norm to the tolerance.
    if (out.lower <= before * (1 + tol)) {
      out.upper = g;
      break;
    }
  }
  if (out.upper == 0) throw DesignError("hinf_norm: the level-set iteration did not converge");
  if (!std::isfinite(out.peak_frequency)) out.peak_frequency = 0;
  return out;
}

HinfNorm grid_peak_gain(const StateSpace& sys, double w_min, double w_max, int points) {
  HinfNorm out;
  for (double w : log_frequencies(w_min, w_max, points)) {
    const double v = sigma_max(sys, w);
    if (v > out.lower) {
      out.lower = v;
      out.peak_frequency = w;
    }
  }
  out.upper = std::numeric_limits<double>::infinity();
  return out;
}

}  // namespace hfc
