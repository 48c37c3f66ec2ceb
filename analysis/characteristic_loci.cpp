#include "analysis/characteristic_loci.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <sstream>

#include "analysis/frequency_response.hpp"
#include "synthesis/lapack.hpp"

namespace hfc {
namespace {

using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

struct Piece {
  ContourPiece kind;
  std::function<cd(double)> at;  // t in [0, 1]
  int initial_samples;
};

// The loop closed with u = -k y: A - k B (I + k D)^-1 C.
Eigen::MatrixXd closed_loop_matrix(const StateSpace& G, double k) {
  const Eigen::Index p = G.outputs();
  const Eigen::MatrixXd L = (Eigen::MatrixXd::Identity(p, p) + k * G.D).inverse();
  return G.A - k * G.B * L * G.C;
}

Eigen::VectorXcd locus_values(const FrequencyEvaluator& G, cd s) {
  const Eigen::MatrixXcd g = G(s);
  if (g.rows() == 1) return g.col(0);
  return Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(g, false).eigenvalues();
}

// Reorders `cur` to follow `prev`: the permutation minimising the summed distance
// (exhaustive for up to 6 loci, greedy beyond).
Eigen::VectorXcd match(const Eigen::VectorXcd& prev, const Eigen::VectorXcd& cur) {
  const int m = static_cast<int>(cur.size());
  if (m <= 1) return cur;
  std::vector<int> perm(m), best;
  std::iota(perm.begin(), perm.end(), 0);
  if (m <= 6) {
    double best_cost = std::numeric_limits<double>::infinity();
    do {
      double c = 0;
      for (int i = 0; i < m && c < best_cost; ++i) c += std::abs(prev[i] - cur[perm[i]]);
      if (c < best_cost) {
        best_cost = c;
        best = perm;
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
  } else {
    std::vector<bool> used(m, false);
    best.assign(m, 0);
    for (int i = 0; i < m; ++i) {
      int arg = -1;
      for (int j = 0; j < m; ++j)
        if (!used[j] && (arg < 0 || std::abs(prev[i] - cur[j]) < std::abs(prev[i] - cur[arg]))) arg = j;
      used[arg] = true;
      best[i] = arg;
    }
  }
  Eigen::VectorXcd out(m);
  for (int i = 0; i < m; ++i) out[i] = cur[best[i]];
  return out;
}

double min_gap(const Eigen::VectorXcd& v) {
  double g = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < v.size(); ++i)
    for (Eigen::Index j = i + 1; j < v.size(); ++j) g = std::min(g, std::abs(v[i] - v[j]));
  return g;
}

struct Sample {
  double t;
  cd s;
  Eigen::VectorXcd lambda;
  ContourPiece kind;
};

// A locus of a rank-deficient G is zero to rounding: its argument is noise,
// so it neither steers the sampling nor crosses the axis. 1e-11 of the largest
// locus at that point is ~1e5 times the rounding of a dense eigenvalue.
constexpr double kZeroLocus = 1e-11;
bool numerically_zero(cd value, const Eigen::VectorXcd& at) {
  return std::abs(value) <= kZeroLocus * at.cwiseAbs().maxCoeff();
}

bool needs_refinement(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b_matched, const ContourOptions& o) {
  const double gap = std::min(min_gap(a), min_gap(b_matched));
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (numerically_zero(a[i], a) && numerically_zero(b_matched[i], b_matched)) continue;
    const double d = std::abs(b_matched[i] - a[i]);
    const double scale = std::max(std::abs(a[i]), std::abs(b_matched[i]));
    if (d > o.max_relative_step * scale + 1e-300) return true;
    if (std::abs(a[i]) > 0 && std::abs(b_matched[i]) > 0 &&
        std::abs(std::arg(b_matched[i] / a[i])) > o.max_angle_step)
      return true;
    if (d > 0.25 * gap) return true;  // loci close together: sample finer to keep them apart
  }
  return false;
}

std::vector<Sample> sample_piece(const FrequencyEvaluator& G, const Piece& p, const ContourOptions& o, int& budget) {
  std::vector<Sample> s;
  const int n0 = std::max(p.initial_samples, 4);
  for (int i = 0; i <= n0; ++i) {
    const double t = static_cast<double>(i) / n0;
    s.push_back({t, p.at(t), locus_values(G, p.at(t)), p.kind});
  }
  budget -= static_cast<int>(s.size());
  for (bool changed = true; changed && budget > 0;) {
    changed = false;
    std::vector<Sample> next{s.front()};
    for (std::size_t i = 1; i < s.size(); ++i) {
      const Sample& a = s[i - 1];
      const Sample& b = s[i];
      if (budget > 0 && b.t - a.t > 1e-12 && needs_refinement(a.lambda, match(a.lambda, b.lambda), o)) {
        const double t = 0.5 * (a.t + b.t);
        next.push_back({t, p.at(t), locus_values(G, p.at(t)), p.kind});
        --budget;
        changed = true;
      }
      next.push_back(b);
    }
    s.swap(next);
  }
  return s;
}

struct Contour {
  std::vector<Piece> upper;  // from the real axis near 0 up the axis and round the arc to +w_max
  std::vector<cd> axis_poles;
  int rhp = 0;
  double w_max = 0, eps = 0;
};

Contour build_contour(const StateSpace& G, const ContourOptions& o) {
  Contour c;
  const Eigen::VectorXcd poles = G.states() ? eigenvalues(G.A) : Eigen::VectorXcd();
  double pmax = 1.0, pmin_nonaxis = std::numeric_limits<double>::infinity();
  std::vector<cd> axis;
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    const cd p = poles[i];
    pmax = std::max(pmax, std::abs(p));
    if (std::abs(p.real()) <= o.axis_tolerance * std::max(1.0, std::abs(p))) {
      axis.push_back(p);
    } else {
      if (p.real() > 0) ++c.rhp;
      pmin_nonaxis = std::min(pmin_nonaxis, std::abs(p));
    }
  }
  c.axis_poles = axis;
  c.w_max = o.w_max > 0 ? o.w_max : 1e4 * pmax;

  // Cluster the axis poles in the upper half plane by frequency.
  std::vector<double> freqs;
  double spread = 0;
  for (const cd& p : axis) {
    const double w = std::abs(p.imag()) < 1e-300 ? 0.0 : p.imag();
    if (w < -o.axis_tolerance * std::max(1.0, std::abs(p))) continue;
    const double wf = std::max(w, 0.0);
    auto it = std::find_if(freqs.begin(), freqs.end(), [&](double f) {
      return std::abs(f - wf) <= 1e3 * o.axis_tolerance * std::max(1.0, f);
    });
    if (it == freqs.end())
      freqs.push_back(wf);
    else
      spread = std::max(spread, std::abs(*it - wf));
    spread = std::max(spread, std::abs(p.real()));
  }
  std::sort(freqs.begin(), freqs.end());
  double min_sep = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < freqs.size(); ++i) min_sep = std::min(min_sep, freqs[i] - freqs[i - 1]);
  double nonzero_min = pmin_nonaxis;
  for (double f : freqs)
    if (f > 0) nonzero_min = std::min(nonzero_min, f);
  if (!std::isfinite(nonzero_min)) nonzero_min = 1.0;
  c.eps = o.indentation_radius > 0 ? o.indentation_radius
                                   : std::max(1e-4 * std::min({1.0, nonzero_min, 0.5 * min_sep}), 1e3 * spread);

  const double eps = c.eps;
  const int ppd = o.points_per_decade;
  auto axis_line = [&](double wa, double wb) {
    const int n = std::max(8, static_cast<int>(ppd * std::log10(wb / wa)));
    return Piece{ContourPiece::PositiveAxis,
                 [wa, wb](double t) { return cd(0.0, wa * std::pow(wb / wa, t)); }, n};
  };
  auto detour = [&](double w, double th0) {
    return Piece{ContourPiece::Indentation,
                 [w, eps, th0](double t) {
                   const double th = th0 + (kPi / 2 - th0) * t;
                   return cd(0.0, w) + eps * cd(std::cos(th), std::sin(th));
                 },
                 40};
  };

  double w = 0;
  std::size_t k = 0;
  if (!freqs.empty() && freqs[0] == 0.0) {
    c.upper.push_back(detour(0.0, 0.0));  // quarter circle from +eps to +j eps
    w = eps;
    k = 1;
  } else {
    const double w1 = 1e-4 * std::min(1.0, nonzero_min);
    c.upper.push_back({ContourPiece::PositiveAxis, [w1](double t) { return cd(0.0, w1 * t); }, 8});
    w = w1;
  }
  for (; k < freqs.size(); ++k) {
    c.upper.push_back(axis_line(w, freqs[k] - eps));
    c.upper.push_back(detour(freqs[k], -kPi / 2));
    w = freqs[k] + eps;
  }
  c.upper.push_back(axis_line(w, c.w_max));
  const double R = c.w_max;
  c.upper.push_back({ContourPiece::Arc,
                     [R](double t) {
                       const double th = kPi / 2 * (1 - t);
                       return R * cd(std::cos(th), std::sin(th));
                     },
                     40});
  return c;
}

cd det_return_difference(const FrequencyEvaluator& G, cd s, const Eigen::MatrixXd& K) {
  const Eigen::MatrixXcd g = G(s);
  return (Eigen::MatrixXcd::Identity(g.rows(), K.cols()) + g * K).determinant();
}

// Argument increment of det(I + G K) along the upper half contour, adaptively sampled.
double upper_half_phase(const FrequencyEvaluator& G, const Contour& c, const Eigen::MatrixXd& k) {
  double total = 0;
  for (const Piece& p : c.upper) {
    const int n = std::max(p.initial_samples, 8);
    std::function<double(double, cd, double, cd, int)> phase = [&](double ta, cd fa, double tb, cd fb,
                                                                   int depth) -> double {
      const double d = std::arg(fb / fa);
      if (std::abs(d) < kPi / 8 || depth > 48) return d;
      const double tm = 0.5 * (ta + tb);
      const cd fm = det_return_difference(G, p.at(tm), k);
      return phase(ta, fa, tm, fm, depth + 1) + phase(tm, fm, tb, fb, depth + 1);
    };
    double ta = 0;
    cd fa = det_return_difference(G, p.at(0), k);
    for (int i = 1; i <= n; ++i) {
      const double tb = static_cast<double>(i) / n;
      const cd fb = det_return_difference(G, p.at(tb), k);
      total += phase(ta, fa, tb, fb, 0);
      ta = tb;
      fa = fb;
    }
  }
  return total;
}

CharacteristicLoci loci_on(const StateSpace& G, const Contour& c, const FrequencyEvaluator& eval,
                           const ContourOptions& o) {
  int budget = o.max_points / 2;
  std::vector<Sample> upper;
  for (const Piece& p : c.upper) {
    std::vector<Sample> s = sample_piece(eval, p, o, budget);
    for (std::size_t i = upper.empty() ? 0 : 1; i < s.size(); ++i) upper.push_back(s[i]);
  }

  CharacteristicLoci out;
  out.axis_poles = c.axis_poles;
  out.rhp_poles = c.rhp;
  out.w_max = c.w_max;
  out.indentation_radius = c.eps;
  // Lower half: the mirror image, traversed in reverse (G has real coefficients).
  const std::size_t nu = upper.size();
  std::vector<cd> s;
  std::vector<Eigen::VectorXcd> lam;
  for (std::size_t i = nu; i-- > 1;) {
    s.push_back(std::conj(upper[i].s));
    lam.push_back(upper[i].lambda.conjugate());
    out.piece.push_back(upper[i].kind == ContourPiece::PositiveAxis ? ContourPiece::NegativeAxis : upper[i].kind);
  }
  for (const Sample& u : upper) {
    s.push_back(u.s);
    lam.push_back(u.lambda);
    out.piece.push_back(u.kind);
  }
  const Eigen::Index m = G.outputs();
  out.lambda.resize(m, static_cast<Eigen::Index>(s.size()));
  out.lambda.col(0) = lam[0];
  for (std::size_t j = 1; j < s.size(); ++j) out.lambda.col(j) = match(out.lambda.col(j - 1), lam[j]);
  out.s = s;
  return out;
}

}  // namespace

CharacteristicLoci characteristic_loci(const StateSpace& G, const ContourOptions& o) {
  G.check_dimensions("characteristic loci");
  if (G.inputs() != G.outputs()) throw DesignError("characteristic loci: G must be square");
  return loci_on(G, build_contour(G, o), FrequencyEvaluator(G), o);
}

int loci_winding(const CharacteristicLoci& loci, std::complex<double> point) {
  double total = 0;
  for (Eigen::Index i = 0; i < loci.lambda.rows(); ++i)
    for (Eigen::Index j = 1; j < loci.lambda.cols(); ++j)
      total += std::arg((loci.lambda(i, j) - point) / (loci.lambda(i, j - 1) - point));
  // The contour is closed: close each locus onto the start of the next one it
  // continues into (the set of values at s[0] equals that at s[end]).
  const Eigen::VectorXcd first = loci.lambda.col(0), last = loci.lambda.col(loci.lambda.cols() - 1);
  const Eigen::VectorXcd closed = match(last, first);
  for (Eigen::Index i = 0; i < closed.size(); ++i) total += std::arg((closed[i] - point) / (last[i] - point));
  return static_cast<int>(std::lround(total / (2 * kPi)));
}

double closed_loop_abscissa(const StateSpace& G, double k) {
  const Eigen::MatrixXd Acl = closed_loop_matrix(G, k);
  return Acl.rows() ? eigenvalues(Acl).real().maxCoeff() : -std::numeric_limits<double>::infinity();
}

bool NyquistGainRange::consistent() const {
  return std::all_of(intervals.begin(), intervals.end(), [](const GainInterval& g) { return g.consistent; }) &&
         std::all_of(crossings.begin(), crossings.end(), [](const LociCrossing& c) { return c.confirmed; });
}

bool NyquistGainRange::verified() const { return consistent() && certificate.valid && certificate_agrees; }

bool NyquistGainRange::all_stable() const {
  return !intervals.empty() &&
         std::all_of(intervals.begin(), intervals.end(), [](const GainInterval& g) { return g.stable; });
}

std::vector<std::pair<double, double>> NyquistGainRange::stable_intervals() const {
  std::vector<std::pair<double, double>> out;
  for (const GainInterval& g : intervals) {
    if (!g.stable) continue;
    if (!out.empty() && out.back().second == g.low)
      out.back().second = g.high;
    else
      out.emplace_back(g.low, g.high);
  }
  return out;
}

std::string NyquistGainRange::stabilising_set() const { return interval_set_text(stable_intervals(), k_max); }

std::string NyquistGainRange::below_resolution_set() const {
  std::vector<std::pair<double, double>> below;
  if (certificate.valid)
    for (auto [lo, hi] : certificate.stable_intervals())
      if (lo < k_resolution) below.emplace_back(lo, std::min(hi, k_resolution));
  return interval_set_text(below, k_max);
}

void require_verified(const NyquistGainRange& r, const std::string& what) {
  if (r.verified()) return;
  throw DesignError(what + ": the stabilising k set is not certified, refusing to report it: generalised Nyquist gives " +
                    r.stabilising_set() + ", the closed-loop eigenvalue certificate gives " +
                    (r.certificate.valid ? r.certificate.stabilising_set() : std::string("no answer")) + " (" +
                    r.disagreement + ")");
}

int nyquist_closed_loop_rhp(const StateSpace& G, const Eigen::MatrixXd& K, const ContourOptions& o) {
  G.check_dimensions("generalised Nyquist");
  if (K.rows() != G.outputs() || K.cols() != G.inputs() || G.inputs() != G.outputs())
    throw DesignError("generalised Nyquist: G must be square and K of its size");
  const Contour c = build_contour(G, o);
  const double wind = 2 * upper_half_phase(FrequencyEvaluator(G), c, K) / (2 * kPi);
  return c.rhp - static_cast<int>(std::lround(wind));
}

NyquistGainRange stabilising_gain_range(const StateSpace& G, double k_max, const ContourOptions& o) {
  if (!(k_max > 0) || !std::isfinite(k_max)) throw DesignError("stabilising_gain_range: k_max must be finite and > 0");
  G.check_dimensions("generalised Nyquist");
  if (G.inputs() != G.outputs()) throw DesignError("generalised Nyquist: G must be square");
  const Contour c = build_contour(G, o);
  const FrequencyEvaluator eval(G);
  const CharacteristicLoci loci = loci_on(G, c, eval, o);
  const Eigen::Index m = G.outputs();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(m, m);
  NyquistGainRange r;
  r.k_max = k_max;
  r.open_loop_rhp_poles = loci.rhp_poles;
  r.open_loop_axis_poles = static_cast<int>(loci.axis_poles.size());

  // Crossings of the negative real axis: where Im(lambda) changes sign along a
  // locus. A sample exactly on the axis gives the crossing directly; otherwise
  // the crossing is refined by bisection along the contour chord (on the
  // imaginary axis the chord is the contour, so the bisection ends at rounding).
  auto add_crossing = [&](double x, cd s, bool on_indentation) {
    if (!(x < 0)) return;
    const double kc = -1.0 / x;
    if (on_indentation) {
      // A closed-loop pole within the indentation radius of an open-loop axis
      // pole: gains this small are below the resolution of the contour.
      r.k_resolution = std::max(r.k_resolution, kc);
    } else if (kc <= k_max) {
      r.crossings.push_back({kc, std::abs(s.imag()), false});
    }
  };
  const Eigen::Index np = loci.lambda.cols();
  for (Eigen::Index i = 0; i < loci.lambda.rows(); ++i) {
    Eigen::Index last = -1;  // last sample with nonzero imaginary part
    for (Eigen::Index j = 0; j < np; ++j) {
      const double im = loci.lambda(i, j).imag();
      if (im == 0 || numerically_zero(loci.lambda(i, j), loci.lambda.col(j))) continue;
      if (last >= 0 && (loci.lambda(i, last).imag() > 0) != (im > 0)) {
        const bool indent = loci.piece[last] == ContourPiece::Indentation || loci.piece[j] == ContourPiece::Indentation;
        if (j - last > 1) {
          for (Eigen::Index q = last + 1; q < j; ++q) add_crossing(loci.lambda(i, q).real(), loci.s[q], indent);
        } else {
          cd a = loci.lambda(i, last), b = loci.lambda(i, j);
          cd sa = loci.s[last], sb = loci.s[j];
          for (int it = 0; it < 60 && std::abs(sb - sa) > 1e-15 * std::abs(sa); ++it) {
            const cd sm = 0.5 * (sa + sb);
            const Eigen::VectorXcd v = locus_values(eval, sm);
            const cd guess = 0.5 * (a + b);
            Eigen::Index best = 0;
            for (Eigen::Index q = 1; q < v.size(); ++q)
              if (std::abs(v[q] - guess) < std::abs(v[best] - guess)) best = q;
            const cd mval = v[best];
            if (mval.imag() == 0) {
              a = b = mval;
              sa = sb = sm;
              break;
            }
            if ((a.imag() > 0) == (mval.imag() > 0)) {
              a = mval;
              sa = sm;
            } else {
              b = mval;
              sb = sm;
            }
          }
          add_crossing(0.5 * (a.real() + b.real()), 0.5 * (sa + sb), indent);
        }
      }
      last = j;
    }
  }
  // Ascending in k (the loci meet the axis in contour order, not gain order),
  // duplicates (the mirror half, several loci at one point) merged.
  std::sort(r.crossings.begin(), r.crossings.end(), [](const LociCrossing& a, const LociCrossing& b) { return a.k < b.k; });
  std::erase_if(r.crossings, [&](const LociCrossing& x) { return x.k <= r.k_resolution; });
  std::vector<LociCrossing> unique;
  for (const LociCrossing& x : r.crossings)
    if (unique.empty() || x.k - unique.back().k > 1e-7 * x.k) unique.push_back(x);
  r.crossings = std::move(unique);
  // The end check: at a crossing the closed loop has an eigenvalue at j w.
  for (LociCrossing& x : r.crossings) {
    const Eigen::VectorXcd ev = eigenvalues(closed_loop_matrix(G, x.k));
    for (Eigen::Index q = 0; q < ev.size(); ++q)
      if (std::abs(ev[q] - cd(0, x.w)) <= 1e-6 * std::max(1.0, x.w) ||
          std::abs(ev[q] - cd(0, -x.w)) <= 1e-6 * std::max(1.0, x.w))
        x.confirmed = true;
    r.critical_gains.push_back(x.k);
  }

  std::vector<double> edges{r.k_resolution};
  edges.insert(edges.end(), r.critical_gains.begin(), r.critical_gains.end());
  if (edges.back() < k_max) edges.push_back(k_max);
  for (std::size_t e = 0; e + 1 < edges.size(); ++e) {
    GainInterval g;
    g.low = edges[e];
    g.high = edges[e + 1];
    const double lo = g.low > 0 ? g.low : g.high * 1e-3;
    g.representative = std::sqrt(lo * g.high);
    const double k = g.representative;
    const double wind = 2 * upper_half_phase(eval, c, k * I) / (2 * kPi);
    g.nyquist_closed_loop_rhp = loci.rhp_poles - static_cast<int>(std::lround(wind));
    g.loci_closed_loop_rhp = loci.rhp_poles - loci_winding(loci, cd(-1.0 / k, 0.0));
    g.stable = g.nyquist_closed_loop_rhp == 0;
    // Eigenvalues at the representative and across the whole interval, from
    // just above its low end to just below its high end (and k_max itself
    // for the last, closed, interval).
    g.closed_loop_abscissa = -std::numeric_limits<double>::infinity();
    bool eig_agree = true;
    std::vector<double> ks{k};
    const double a = g.low > 0 ? g.low * (1 + 1e-4) : lo, b = g.high * (1 - 1e-4);
    for (int q = 0; q <= 8; ++q) ks.push_back(a * std::pow(b / a, q / 8.0));
    if (e + 2 == edges.size()) ks.push_back(g.high);
    for (double kk : ks) {
      const Eigen::MatrixXd Acl = closed_loop_matrix(G, kk);
      g.closed_loop_abscissa = std::max(g.closed_loop_abscissa, Acl.rows() ? eigenvalues(Acl).real().maxCoeff() : -1.0);
      if (certifiably_hurwitz(Acl) != g.stable) eig_agree = false;
    }
    g.consistent = eig_agree && g.loci_closed_loop_rhp == g.nyquist_closed_loop_rhp;
    r.intervals.push_back(g);
  }

  // The independent certificate, and the comparison on (k_resolution, k_max].
  std::ostringstream why;
  if (G.D.size() && G.D.cwiseAbs().maxCoeff() != 0) {
    r.certificate.failure = "the eigenvalue certificate needs a strictly proper loop (D = 0)";
  } else {
    r.certificate = eigenvalue_gain_certificate(G, k_max);
  }
  if (!r.certificate.valid) {
    why << "certificate: " << r.certificate.failure;
  } else {
    std::vector<std::pair<double, double>> cert;
    for (auto [lo, hi] : r.certificate.stable_intervals())
      if (hi > r.k_resolution) cert.emplace_back(std::max(lo, r.k_resolution), hi);
    const auto loci_set = r.stable_intervals();
    auto near = [](double x, double y) { return std::abs(x - y) <= 1e-6 * std::max(std::abs(x), std::abs(y)); };
    r.certificate_agrees = cert.size() == loci_set.size();
    for (std::size_t q = 0; r.certificate_agrees && q < cert.size(); ++q)
      r.certificate_agrees = near(cert[q].first, loci_set[q].first) && near(cert[q].second, loci_set[q].second);
    if (!r.certificate_agrees)
      why << "the loci give " << r.stabilising_set() << ", the closed-loop eigenvalue certificate gives "
          << interval_set_text(cert, k_max);
  }
  if (!r.consistent()) {
    for (const GainInterval& g : r.intervals)
      if (!g.consistent)
        why << (why.tellp() ? "; " : "") << "interval (" << g.low << ", " << g.high << "): Nyquist " << g.nyquist_closed_loop_rhp
            << " RHP poles, loci " << g.loci_closed_loop_rhp << ", eigenvalues disagree or max Re = " << g.closed_loop_abscissa;
    for (const LociCrossing& x : r.crossings)
      if (!x.confirmed)
        why << (why.tellp() ? "; " : "") << "crossing k = " << x.k << " at w = " << x.w
            << " rad/s has no closed-loop eigenvalue at j w";
  }
  r.disagreement = why.str();
  return r;
}

}  // namespace hfc
