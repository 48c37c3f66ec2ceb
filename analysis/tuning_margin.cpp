#include "analysis/tuning_margin.hpp"

#include <sstream>

#include "analysis/characteristic_loci.hpp"
#include "analysis/gain_certificate.hpp"
#include "analysis/loops.hpp"
#include "synthesis/lapack.hpp"

namespace hfc {

TuningMargin tuning_margin(const StateSpace& G_in, double k_p) {
  if (G_in.inputs() != G_in.outputs()) throw DesignError("tuning margin: G_in must be square");
  const Eigen::Index m = G_in.outputs();
  const StateSpace g22 = deviation_loop_g22(G_in, k_p * Eigen::MatrixXd::Identity(m, m));
  if (g22.states() && !certifiably_hurwitz(g22.A)) {
    std::ostringstream o;
    o << "tuning margin: the nominal outer loop with k_p = " << k_p
      << " is not stable, so G22 is unstable and the small-gain margin (2.23) does not apply";
    throw DesignError(o.str());
  }
  TuningMargin t;
  t.k_p = k_p;
  t.g22 = hinf_norm(g22);
  t.admissible_delta = 1.0 / t.g22.upper;
  return t;
}

KpVerdict assess_kp(const StateSpace& G_in, const TuningMargin& margin, const Eigen::VectorXd& diagonal) {
  if (diagonal.size() != G_in.outputs())
    throw DesignError("K_p must have " + std::to_string(G_in.outputs()) + " diagonal entries");
  KpVerdict v;
  v.diagonal = diagonal;
  v.max_deviation = (diagonal.array() - margin.k_p).abs().maxCoeff();
  v.inside_guaranteed_box = v.max_deviation < margin.admissible_delta;
  const Eigen::MatrixXd K = diagonal.asDiagonal().toDenseMatrix();
  const StateSpace loop = unity_feedback(G_in, K);
  v.closed_loop_abscissa = loop.states() ? spectral_abscissa(loop.A) : -1.0;
  const bool by_eigenvalues = certifiably_hurwitz(loop.A);
  v.nyquist_closed_loop_rhp = nyquist_closed_loop_rhp(G_in, K);
  const bool by_nyquist = v.nyquist_closed_loop_rhp == 0;
  std::ostringstream o;
  o << "K_p = diag(";
  for (Eigen::Index i = 0; i < diagonal.size(); ++i) o << (i ? ", " : "") << diagonal[i];
  o << ")";
  if (by_eigenvalues != by_nyquist || (v.inside_guaranteed_box && !by_eigenvalues)) {
    std::ostringstream e;
    e << "K_p verdicts disagree for " << o.str() << ": closed-loop eigenvalues say "
      << (by_eigenvalues ? "stable" : "not stable") << " (max Re = " << v.closed_loop_abscissa
      << "), the generalised Nyquist count says " << v.nyquist_closed_loop_rhp << " RHP poles"
      << (v.inside_guaranteed_box ? ", and ||Delta|| is inside the (2.23) box, which guarantees stability" : "")
      << "; refusing to report a verdict";
    throw DesignError(e.str());
  }
  v.stable = by_eigenvalues;
  o << ": ||Delta||_inf = " << v.max_deviation << (v.inside_guaranteed_box ? " < " : " >= ")
    << margin.admissible_delta << " -> ";
  if (v.inside_guaranteed_box)
    o << "inside the guaranteed box (stable by (2.23), by its eigenvalues and by the Nyquist count)";
  else
    o << "NOT guaranteed by (2.23); closed-loop eigenvalues and the Nyquist count say "
      << (v.stable ? "stable" : "UNSTABLE") << " (max Re = " << v.closed_loop_abscissa << ")";
  v.verdict = o.str();
  return v;
}

}  // namespace hfc
