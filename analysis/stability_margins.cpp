#include "analysis/stability_margins.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>

#include "analysis/frequency_response.hpp"
#include "analysis/gain_certificate.hpp"
#include "analysis/hinf_norm.hpp"
#include "synthesis/lapack.hpp"

namespace hfc {
namespace {

using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kGainCeiling = 1e6;  // 120 dB: beyond it a gain margin is reported as infinite
// 1000 points over the ~10 decades of grid_for: ~2.3 % apart, enough to
// separate the crossovers of the loops here (each is then bisected).
constexpr int kGridPoints = 1000;

// Frequencies spanning the dynamics: three decades beyond the slowest and
// fastest poles.
std::vector<double> grid_for(const Eigen::MatrixXd& A) {
  double lo = 1.0, hi = 1.0;
  if (A.rows()) {
    const Eigen::VectorXcd p = eigenvalues(A);
    for (Eigen::Index i = 0; i < p.size(); ++i) {
      const double a = std::abs(p[i]);
      if (a > 1e-9) lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
  }
  return log_frequencies(1e-3 * lo, 1e3 * hi, kGridPoints);
}

// Roots of f on the grid (sign changes of the precomputed f(w[i])), refined
// by bisection in log w to 1e-14 relative (neighbours are ~2 % apart: 41
// halvings; 50 allowed).
template <class F>
std::vector<double> grid_roots(const std::vector<double>& w, const std::vector<double>& fw, F f) {
  std::vector<double> roots;
  for (std::size_t i = 1; i < w.size(); ++i) {
    const double fa = fw[i - 1], fb = fw[i];
    if (std::isfinite(fa) && std::isfinite(fb) && (fa < 0) != (fb < 0)) {
      double a = w[i - 1], b = w[i], ya = fa;
      for (int it = 0; it < 50 && b - a > 1e-14 * b; ++it) {
        const double m = std::sqrt(a * b);
        const double ym = f(m);
        if ((ym < 0) == (ya < 0)) {
          a = m;
          ya = ym;
        } else {
          b = m;
        }
      }
      roots.push_back(std::sqrt(a * b));
    }
  }
  return roots;
}

double golden_min(const std::function<double(double)>& f, double a, double b, int iterations) {
  const double r = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - r * (b - a), d = a + r * (b - a), fc = f(c), fd = f(d);
  for (int i = 0; i < iterations; ++i) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - r * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd, d = a + r * (b - a), fd = f(d);
    }
  }
  return std::min(fc, fd);
}

// mu of M over diagonal complex perturbations, bounded above by
// min_D sigma_max(D M D^-1) (log-convex in D: coordinate golden sections).
double mu_upper_bound(const Eigen::MatrixXcd& M) {
  const Eigen::Index m = M.rows();
  // sigma_max from the Gram matrix X^H X: in closed form for 2 x 2 (the
  // usual case here), a Hermitian eigensolver otherwise. Measured: 2 x 2
  // closed form ~30x faster than JacobiSVD, which dominated the main job.
  auto smax = [](const Eigen::MatrixXcd& X) {
    const Eigen::MatrixXcd W = X.adjoint() * X;
    if (W.rows() == 2) {
      const double a = W(0, 0).real(), d = W(1, 1).real(), b2 = std::norm(W(0, 1));
      const double tr = a + d, disc = std::max(0.0, 0.25 * (a - d) * (a - d) + b2);
      return std::sqrt(std::max(0.0, 0.5 * tr + std::sqrt(disc)));
    }
    return std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>(W, Eigen::EigenvaluesOnly).eigenvalues()(W.rows() - 1)));
  };
  if (m == 1) return std::abs(M(0, 0));
  Eigen::VectorXd d = Eigen::VectorXd::Zero(m);  // log scalings, d(m-1) = 0 fixed
  auto scaled = [&](const Eigen::VectorXd& dd) {
    Eigen::MatrixXcd X = M;
    for (Eigen::Index i = 0; i < m; ++i)
      for (Eigen::Index j = 0; j < m; ++j) X(i, j) *= std::exp(dd[i] - dd[j]);
    return smax(X);
  };
  double best = scaled(d);
  for (int sweep = 0; sweep < (m == 2 ? 1 : 4); ++sweep)
    for (Eigen::Index i = 0; i + 1 < m; ++i) {
      auto f = [&](double x) {
        Eigen::VectorXd dd = d;
        dd[i] = x;
        return scaled(dd);
      };
      // Recover the minimiser by a second golden pass recording the argument.
      double a = d[i] - 12, b = d[i] + 12;
      const double r = 0.5 * (std::sqrt(5.0) - 1);
      double c = b - r * (b - a), e = a + r * (b - a), fc = f(c), fe = f(e);
      for (int it = 0; it < 45; ++it) {  // 24 * 0.618^45 ~ 1e-8 in log d
        if (fc < fe) {
          b = e, e = c, fe = fc, c = b - r * (b - a), fc = f(c);
        } else {
          a = c, c = e, fc = fe, e = a + r * (b - a), fe = f(e);
        }
      }
      d[i] = fc < fe ? c : e;
      best = std::min(best, std::min(fc, fe));
    }
  return best;
}

StateSpace sensitivity_plus(const StateSpace& L, double skew) {
  // S = (I + L)^-1 = {A - B C, B, -C, I}; plus (sigma - 1)/2 I.
  const Eigen::Index m = L.outputs();
  return {L.A - L.B * L.C, L.B, -L.C, 0.5 * (1 + skew) * Eigen::MatrixXd::Identity(m, m)};
}

// Where A - k B C has its axis eigenvalue (the one nearest the axis).
double axis_frequency(const StateSpace& l, double k) {
  const Eigen::VectorXcd ev = eigenvalues(l.A - k * l.B * l.C);
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < ev.size(); ++i)
    if (std::abs(ev[i].real()) < std::abs(ev[best].real())) best = i;
  return std::abs(ev[best].imag());
}

LoopMargins siso_margins(const StateSpace& l, const std::string& channel, double skew) {
  LoopMargins r;
  r.channel = channel;
  const FrequencyEvaluator eval(l);
  const std::vector<double> w = grid_for(l.A);
  auto at = [&](double x) { return eval(cd(0, x))(0, 0); };

  // Gain margins by the eigenvalue certificate: the stable interval around k = 1.
  const GainCertificate cert = eigenvalue_gain_certificate(l, kGainCeiling);
  if (!cert.valid) throw DesignError("margins: " + channel + ": " + cert.failure);
  double lo = -1, hi = -1;
  for (auto [a, b] : cert.stable_intervals())
    if (a < 1 && 1 < b) lo = a, hi = b;
  if (lo < 0) throw DesignError("margins: " + channel + ": the nominal loop is not stable, so it has no margins");
  r.gain_margin_up_db = hi >= kGainCeiling ? kInf : to_db(hi);
  r.gain_margin_up_frequency = hi >= kGainCeiling ? 0 : axis_frequency(l, hi);
  r.gain_margin_down_db = lo <= 0 ? -kInf : to_db(lo);
  r.gain_margin_down_frequency = lo <= 0 ? 0 : axis_frequency(l, lo);

  // The same margins from the frequency response: phase crossovers
  // (Im l = 0, Re l < 0) give the gains -1 / l(jw) that put a closed-loop
  // pole on the axis; w = 0 counts where l(0) is finite and negative.
  std::vector<cd> lw(w.size());
  std::vector<double> im(w.size()), mag(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    lw[i] = at(w[i]);
    im[i] = lw[i].imag();
    mag[i] = std::abs(lw[i]) - 1.0;
  }
  std::vector<double> crossover_gains;
  for (double x : grid_roots(w, im, [&](double x) { return at(x).imag(); })) {
    const cd v = at(x);
    if (v.real() < 0) crossover_gains.push_back(-1.0 / v.real());
  }
  if (l.A.rows() && certifiably_hurwitz(l.A)) {
    const double dc = (-l.C * l.A.partialPivLu().solve(l.B))(0, 0);
    if (dc < 0) crossover_gains.push_back(-1.0 / dc);
  }
  double fd_hi = kInf, fd_lo = 0;
  for (double k : crossover_gains) {
    if (k > 1 && k < fd_hi) fd_hi = k;
    if (k < 1 && k > fd_lo) fd_lo = k;
  }
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(std::abs(a), std::abs(b)); };
  const bool up_ok = hi >= kGainCeiling ? !(fd_hi < kGainCeiling * (1 - 1e-6)) : same(fd_hi, hi);
  const bool down_ok = lo <= 0 ? fd_lo == 0 : same(fd_lo, lo);
  r.certified = up_ok && down_ok;

  // Phase and delay margins at the gain crossovers |l(jw)| = 1.
  r.phase_margin_deg = kInf;
  r.delay_margin_s = kInf;
  for (double x : grid_roots(w, mag, [&](double x) { return std::abs(at(x)) - 1.0; })) {
    double pm = 180.0 + std::arg(at(x)) * 180.0 / kPi;
    if (pm > 180) pm -= 360;
    if (pm < r.phase_margin_deg) {
      r.phase_margin_deg = pm;
      r.phase_crossover_frequency = x;
    }
    const double dm = (pm < 0 ? pm + 360 : pm) * kPi / 180.0 / x;
    if (dm < r.delay_margin_s) {
      r.delay_margin_s = dm;
      r.delay_margin_frequency = x;
    }
  }

  // Disk margin.
  const HinfNorm n = hinf_norm(sensitivity_plus(l, skew));
  r.disk_alpha = 1.0 / n.upper;
  r.disk_peak_frequency = n.peak_frequency;
  disk_to_margins(r.disk_alpha, skew, r.disk_gain_low, r.disk_gain_high, r.disk_phase_margin_deg);
  return r;
}

}  // namespace

double to_db(double gain) {
  if (gain <= 0) return -kInf;
  if (!std::isfinite(gain)) return kInf;
  return 20 * std::log10(gain);
}

void disk_to_margins(double alpha, double skew, double& gain_low, double& gain_high, double& phase_deg) {
  // The disk {(1 + (1 - sigma)/2 d) / (1 - (1 + sigma)/2 d) : |d| <= alpha}
  // meets the real axis at gain_low and gain_high; its phase margin is where
  // it meets the unit circle: cos(phi) = (1 + lo hi) / (lo + hi).
  gain_low = std::max(0.0, (2 - alpha * (1 - skew)) / (2 + alpha * (1 + skew)));
  gain_high = alpha * (1 + skew) >= 2 ? kInf : (2 + alpha * (1 - skew)) / (2 - alpha * (1 + skew));
  const double c = std::isfinite(gain_high) ? (1 + gain_low * gain_high) / (gain_low + gain_high) : gain_low;
  phase_deg = (c <= -1 ? 180.0 : c >= 1 ? 0.0 : std::acos(c) * 180.0 / kPi);
}

StateSpace loop_at_a_time(const StateSpace& L, Eigen::Index i) {
  if (i < 0 || i >= L.inputs() || L.inputs() != L.outputs()) throw DesignError("loop_at_a_time: no channel " + std::to_string(i));
  Eigen::MatrixXd A = L.A;
  for (Eigen::Index j = 0; j < L.inputs(); ++j)
    if (j != i) A -= L.B.col(j) * L.C.row(j);
  return {A, L.B.col(i), L.C.row(i), Eigen::MatrixXd::Zero(1, 1)};
}

bool BreakPointMargins::certified() const {
  return std::all_of(loops.begin(), loops.end(), [](const LoopMargins& l) { return l.certified; });
}

BreakPointMargins loop_margins(const StateSpace& L, const std::vector<std::string>& channels, const std::string& where,
                               double skew) {
  L.check_dimensions("margins at the " + where);
  const Eigen::Index m = L.outputs();
  if (L.inputs() != m) throw DesignError("margins at the " + where + ": L must be square");
  if (L.D.size() && L.D.cwiseAbs().maxCoeff() != 0) throw DesignError("margins at the " + where + ": D must be zero");
  if (static_cast<Eigen::Index>(channels.size()) != m)
    throw DesignError("margins at the " + where + ": " + std::to_string(channels.size()) + " channel names for " +
                      std::to_string(m) + " channels");
  if (!(skew > -1 && skew < 1))  // |sigma| < 1 keeps the disk bounded on both sides
    throw DesignError("margins: skew must be in (-1, 1)");
  if (!certifiably_hurwitz(L.A - L.B * L.C))
    throw DesignError("margins at the " + where + ": the closed loop is not stable, so it has no margins");
  BreakPointMargins out;
  out.where = where;
  out.skew = skew;
  for (Eigen::Index i = 0; i < m; ++i) {
    out.loops.push_back(siso_margins(loop_at_a_time(L, i), channels[i], skew));
  }
  const StateSpace M = sensitivity_plus(L, skew);
  const HinfNorm full = hinf_norm(M);
  MultiloopDiskMargin& ml = out.multiloop;
  ml.alpha_lower_bound = 1.0 / full.upper;
  const FrequencyEvaluator eval(M);
  // mu on a grid of 400 points, then each of the three largest local maxima
  // refined by golden section between its neighbours, and mu at the full
  // norm's peak (where sigma_max, an upper bound on mu, is largest).
  const std::vector<double> w = log_frequencies(grid_for(M.A).front(), grid_for(M.A).back(), 400);
  std::vector<double> mu(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) mu[i] = mu_upper_bound(eval(cd(0, w[i])));
  std::vector<std::size_t> maxima;
  for (std::size_t i = 0; i < w.size(); ++i)
    if ((i == 0 || mu[i] >= mu[i - 1]) && (i + 1 == w.size() || mu[i] >= mu[i + 1])) maxima.push_back(i);
  std::sort(maxima.begin(), maxima.end(), [&](std::size_t a, std::size_t b) { return mu[a] > mu[b]; });
  double peak = 0;
  for (std::size_t q = 0; q < std::min<std::size_t>(3, maxima.size()); ++q) {
    const std::size_t i = maxima[q];
    if (mu[i] > peak) peak = mu[i], ml.peak_frequency = w[i];
    const double a = std::log(w[i > 0 ? i - 1 : 0]), b = std::log(w[std::min(i + 1, w.size() - 1)]);
    peak = std::max(peak, -golden_min([&](double x) { return -mu_upper_bound(eval(cd(0, std::exp(x)))); }, a, b, 30));
  }
  if (full.peak_frequency > 0) peak = std::max(peak, mu_upper_bound(eval(cd(0, full.peak_frequency))));
  ml.alpha = 1.0 / peak;
  disk_to_margins(ml.alpha, skew, ml.gain_low, ml.gain_high, ml.phase_margin_deg);
  return out;
}

}  // namespace hfc
