#include "synthesis/weight_calibration.hpp"

#include <cmath>
#include <nlopt.hpp>

#include "synthesis/state_space.hpp"

namespace hfc {
namespace {

struct Evaluation {
  bool ok = false;
  double gamma_star = 0;
  Eigen::MatrixXd F;
};

template <class Problem>  // HinfProblem or const HinfProblem
auto& target(Problem& p, CalibrationParameter::Matrix m) {
  switch (m) {
    case CalibrationParameter::Matrix::C: return p.C;
    case CalibrationParameter::Matrix::D: return p.D;
    default: return p.E;
  }
}

HinfProblem with_parameters(const CalibrationProblem& cp, const std::vector<double>& x) {
  HinfProblem p = cp.start;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto& par = cp.free[i];
    target(p, par.matrix)(par.row, par.col) = par.positive ? std::exp(x[i]) : x[i];
  }
  return p;
}

Evaluation evaluate(const CalibrationProblem& cp, const HinfProblem& p) {
  Evaluation e;
  GammaSearchOptions o;
  o.upper_bound = 20.0 * cp.gamma_star_reference;
  o.relative_tolerance = 1e-9;
  o.margin = cp.gamma_margin;
  try {
    const HinfDesign d = design_hinf_state_feedback(p, o);
    e.ok = true;
    e.gamma_star = d.gamma_star;
    e.F = d.F;
  } catch (const DesignError&) {
    e.ok = false;
  }
  return e;
}

double objective(const CalibrationProblem& cp, const Evaluation& e) {
  if (!e.ok) return 1e12;
  const double f = ((e.F - cp.F_reference) / cp.F_resolution).squaredNorm();
  const double g = (e.gamma_star - cp.gamma_star_reference) / cp.gamma_resolution;
  return f + g * g;
}

}  // namespace

CalibrationResult calibrate_weights(const CalibrationProblem& cp) {
  cp.start.check_dimensions("weight calibration start");
  if (cp.free.empty()) throw DesignError("weight calibration: no free parameters");
  if (!(cp.gamma_star_reference > 0)) throw DesignError("weight calibration: gamma_star_reference must be > 0");
  if (cp.F_reference.rows() != cp.start.B.cols() || cp.F_reference.cols() != cp.start.A.rows())
    throw DesignError("weight calibration: F_reference must be inputs x states");

  std::vector<double> x(cp.free.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto& par = cp.free[i];
    const double v = target(cp.start, par.matrix)(par.row, par.col);
    if (par.positive && !(v > 0))
      throw DesignError("weight calibration: a positive parameter must start > 0");
    x[i] = par.positive ? std::log(v) : v;
  }

  int evaluations = 0;
  double best = 1e300;
  struct Ctx {
    const CalibrationProblem* cp;
    int* evaluations;
    double* best;
  } ctx{&cp, &evaluations, &best};
  auto f = [](const std::vector<double>& v, std::vector<double>&, void* data) -> double {
    auto* c = static_cast<Ctx*>(data);
    const double o = objective(*c->cp, evaluate(*c->cp, with_parameters(*c->cp, v)));
    ++*c->evaluations;
    *c->best = std::min(*c->best, o);
    if (c->cp->progress && *c->evaluations % 100 == 0) c->cp->progress(*c->evaluations, *c->best);
    return o;
  };

  double value = 0;
  // Subplex explores, BOBYQA polishes; a second round restarts both from the
  // polished point, which escapes the stalls a single pass shows from far starts.
  for (auto algorithm : {nlopt::LN_SBPLX, nlopt::LN_BOBYQA, nlopt::LN_SBPLX, nlopt::LN_BOBYQA}) {
    if (evaluations >= cp.max_evaluations) break;
    nlopt::opt opt(algorithm, static_cast<unsigned>(x.size()));
    opt.set_min_objective(f, &ctx);
    opt.set_maxeval(std::max(1, (cp.max_evaluations - evaluations) / 2));
    opt.set_xtol_rel(1e-10);
    opt.set_ftol_abs(1e-10);
    std::vector<double> step(x.size(), 0.05);
    opt.set_initial_step(step);
    try {
      opt.optimize(x, value);
    } catch (const nlopt::roundoff_limited&) {
      // the objective is as good as the gamma bisection allows
    }
  }

  CalibrationResult r;
  r.calibrated = with_parameters(cp, x);
  const Evaluation e = evaluate(cp, r.calibrated);
  if (!e.ok) throw DesignError("weight calibration ended at an infeasible point");
  r.gamma_star = e.gamma_star;
  r.F = e.F;
  r.F_error = e.F - cp.F_reference;
  r.gamma_star_error = e.gamma_star - cp.gamma_star_reference;
  r.worst_error_in_resolution_units =
      std::max(r.F_error.cwiseAbs().maxCoeff() / cp.F_resolution,
               std::abs(r.gamma_star_error) / cp.gamma_resolution);
  r.evaluations = evaluations;
  return r;
}

}  // namespace hfc
