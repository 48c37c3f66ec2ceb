#include "synthesis/formation/vertex_optimiser.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>

namespace hfc::formation {
namespace {

// A small smooth problem both solvers read: variables z (2 or 3), objective
// f(z) = q * |z_u|^2 + w'z, constraints a_k'z + b_k <= 0, and for a ball bound
// |z_u|^2 - v^2 <= 0; variable bounds lo <= z <= hi.
struct SmoothProblem {
  int n = 3;
  double q = 0;
  Eigen::VectorXd w, lo, hi, start;
  std::vector<Eigen::VectorXd> a;
  std::vector<double> b;
  bool ball = false;
  double v = 1;
  int m() const { return static_cast<int>(a.size()) + (ball ? 1 : 0); }
};

double objective(const SmoothProblem& P, const double* z, double* grad) {
  double f = 0;
  for (int i = 0; i < P.n; ++i) {
    f += P.w[i] * z[i];
    if (grad) grad[i] = P.w[i];
  }
  for (int i = 0; i < 2; ++i) {
    f += P.q * z[i] * z[i];
    if (grad) grad[i] += 2 * P.q * z[i];
  }
  return f;
}

void constraints(const SmoothProblem& P, const double* z, double* g, double* jac /* m x n row-major */) {
  int k = 0;
  for (; k < static_cast<int>(P.a.size()); ++k) {
    g[k] = P.b[k];
    for (int i = 0; i < P.n; ++i) {
      g[k] += P.a[k][i] * z[i];
      if (jac) jac[k * P.n + i] = P.a[k][i];
    }
  }
  if (P.ball) {
    g[k] = z[0] * z[0] + z[1] * z[1] - P.v * P.v;
    if (jac) {
      for (int i = 0; i < P.n; ++i) jac[k * P.n + i] = 0;
      jac[k * P.n] = 2 * z[0];
      jac[k * P.n + 1] = 2 * z[1];
    }
  }
}

Eigen::VectorXd solve_nlopt(const SmoothProblem& P) {
  nlopt::opt opt(nlopt::LD_SLSQP, P.n);
  opt.set_lower_bounds(std::vector<double>(P.lo.data(), P.lo.data() + P.n));
  opt.set_upper_bounds(std::vector<double>(P.hi.data(), P.hi.data() + P.n));
  opt.set_min_objective(
      [](unsigned, const double* z, double* g, void* d) { return objective(*static_cast<const SmoothProblem*>(d), z, g); },
      const_cast<SmoothProblem*>(&P));
  const int m = P.m();
  opt.add_inequality_mconstraint(
      [](unsigned, double* g, unsigned, const double* z, double* jac, void* d) {
        constraints(*static_cast<const SmoothProblem*>(d), z, g, jac);
      },
      const_cast<SmoothProblem*>(&P), std::vector<double>(m, 1e-12));
  opt.set_xtol_abs(1e-12);
  opt.set_ftol_abs(1e-14);
  opt.set_maxeval(500);
  std::vector<double> z(P.start.data(), P.start.data() + P.n);
  double f = 0;
  try {
    opt.optimize(z, f);
  } catch (const nlopt::roundoff_limited&) {
  }
  return Eigen::Map<Eigen::VectorXd>(z.data(), P.n);
}

class IpoptAdapter : public Ipopt::TNLP {
 public:
  explicit IpoptAdapter(const SmoothProblem& P) : P_(P), z_(P.start) {}
  const Eigen::VectorXd& solution() const { return z_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = P_.n;
    m = P_.m();
    nnz_jac = n * m;
    nnz_h = 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m, Ipopt::Number* gl,
                       Ipopt::Number* gu) override {
    for (int i = 0; i < n; ++i) {
      xl[i] = P_.lo[i];
      xu[i] = P_.hi[i];
    }
    for (int k = 0; k < m; ++k) {
      gl[k] = -1e19;
      gu[k] = 0;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool, Ipopt::Number*) override {
    for (int i = 0; i < n; ++i) x[i] = P_.start[i];
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = objective(P_, x, nullptr);
    return true;
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    objective(P_, x, g);
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    constraints(P_, x, g, nullptr);
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index, Ipopt::Index* rows,
                  Ipopt::Index* cols, Ipopt::Number* values) override {
    if (!values) {
      for (int k = 0; k < m; ++k)
        for (int i = 0; i < n; ++i) {
          rows[k * n + i] = k;
          cols[k * n + i] = i;
        }
      return true;
    }
    std::vector<double> g(m);
    constraints(P_, x, g.data(), values);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    z_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

 private:
  const SmoothProblem& P_;
  Eigen::VectorXd z_;
};

Eigen::VectorXd solve_ipopt(const SmoothProblem& P) {
  // One application per thread: creating it costs more than a small solve.
  thread_local Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  if (!IsValid(app)) {
    app = IpoptApplicationFactory();
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetStringValue("hessian_approximation", "limited-memory");
    app->Options()->SetNumericValue("tol", 1e-10);
    app->Options()->SetNumericValue("constr_viol_tol", 1e-10);
    app->Options()->SetIntegerValue("max_iter", 500);
    if (app->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt failed to initialise");
  }
  Ipopt::SmartPtr<IpoptAdapter> nlp = new IpoptAdapter(P);
  app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  return nlp->solution();
}

Eigen::VectorXd solve(const SmoothProblem& P, Solver s) { return s == Solver::Ipopt ? solve_ipopt(P) : solve_nlopt(P); }

// Both solvers may end a hair outside U (within their constraint tolerance);
// the vertex value must lie inside it, so project back.
Eigen::Vector2d project_into(const VelocityBound& U, Eigen::Vector2d u) {
  if (U.kind == VelocityBound::Kind::Ball) {
    if (u.norm() > U.v_max) u *= U.v_max / u.norm();
  } else {
    u = u.cwiseMax(-U.v_max).cwiseMin(U.v_max);
  }
  return u;
}

Eigen::Matrix2d rotation(double a) {
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R;
}

}  // namespace

std::string to_string(Solver s) { return s == Solver::Ipopt ? "ipopt" : "nlopt"; }

VertexSolution optimise_vertex(const std::vector<VertexConstraint>& cs, const VelocityBound& U,
                               const Eigen::Vector2d& progress, bool least_speed, const VertexOptions& o) {
  const double v = U.v_max;
  const bool ball = U.kind == VelocityBound::Kind::Ball;
  // Stage 1: max t  s.t.  c_k'u + t v <= 0,  u in U.
  SmoothProblem P;
  P.n = 3;
  P.w = Eigen::Vector3d(0, 0, -1);
  P.lo = Eigen::Vector3d(-v, -v, -2);
  P.hi = Eigen::Vector3d(v, v, 2);
  P.start = Eigen::Vector3d(0, 0, -1);
  P.ball = ball;
  P.v = v;
  for (const auto& k : cs) {
    P.a.push_back(Eigen::Vector3d(k.c.x(), k.c.y(), v));
    P.b.push_back(0.0);
  }
  const Eigen::VectorXd z = solve(P, o.solver);
  VertexSolution s;
  s.u = project_into(U, z.head<2>());
  s.best_margin = vertex_margin(cs, s.u, U);
  if (!(s.best_margin > o.min_margin)) {
    s.margin = s.best_margin;
    return s;
  }
  // Stage 2: the secondary objective, keeping (1 - slack) of the margin.
  const double t_min = (1 - o.secondary_slack) * s.best_margin;
  SmoothProblem Q;
  Q.n = 2;
  Q.q = least_speed ? 1.0 : 0.0;
  Q.w = least_speed ? Eigen::Vector2d::Zero().eval() : Eigen::Vector2d(-progress);
  Q.lo = Eigen::Vector2d(-v, -v);
  Q.hi = Eigen::Vector2d(v, v);
  Q.start = s.u;
  Q.ball = ball;
  Q.v = v;
  for (const auto& k : cs) {
    Q.a.push_back(k.c);
    Q.b.push_back(t_min * v);
  }
  const Eigen::Vector2d u2 = project_into(U, solve(Q, o.solver));
  const double m2 = vertex_margin(cs, u2, U);
  if (m2 >= t_min * (1 - 1e-6)) s.u = u2;  // else keep the stage-1 point
  s.margin = vertex_margin(cs, s.u, U);
  s.feasible = s.margin > o.min_margin;
  return s;
}

VertexTable optimise_vertex_table(const PolarPartition& p, const VelocityBound& U, const VertexOptions& o) {
  if (!(U.v_max > 0) || !std::isfinite(U.v_max)) throw std::invalid_argument("v_max must be a positive finite speed");
  // A ball bound is rotation invariant, and the cells of a ring are rotated
  // copies of its first sector (the constraints do not depend on the ring either,
  // except ring 1 whose inner arc is a point): solve sector 1 of ring 1 and of
  // ring 2 once per label, then rotate. A box bound is solved cell by cell.
  const bool symmetric = U.kind == VelocityBound::Kind::Ball;
  struct Solved {
    std::array<VertexSolution, 4> v;
    std::string reason;
  };
  auto solve_cell = [&](const CellIndex& c, ControlLabel l) {
    const CellConstraints cc = cell_constraints(p, c, l);
    Solved s{{}, cc.infeasible_reason};
    if (!s.reason.empty()) return s;
    for (int m = 0; m < 4; ++m)
      s.v[m] = optimise_vertex(cc.at[m], U, progress_direction(p, c, l), l == ControlLabel::C0, o);
    return s;
  };
  std::vector<std::pair<std::pair<int, ControlLabel>, Solved>> canonical;  // ((ring class, label), solution)
  VertexTable t{p, U, {}};
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j)
      for (ControlLabel l : kAllLabels) {
        const CellIndex c{i, j};
        if (!label_allowed(p, c, l)) continue;
        Solved s;
        if (symmetric) {
          const int cls = i == 1 ? 1 : 2;
          auto it = std::find_if(canonical.begin(), canonical.end(),
                                 [&](const auto& k) { return k.first == std::make_pair(cls, l); });
          if (it == canonical.end()) {
            canonical.push_back({{cls, l}, solve_cell({cls, 1}, l)});
            it = canonical.end() - 1;
          }
          s = it->second;
          const Eigen::Matrix2d R = rotation(p.theta(j));
          for (auto& v : s.v) v.u = project_into(U, R * v.u);
        } else {
          s = solve_cell(c, l);
        }
        const CellConstraints cc = cell_constraints(p, c, l);
        CellLabelEntry e{c, l, {}, {}, std::numeric_limits<double>::infinity(), false, s.reason};
        if (!s.reason.empty()) e.margin = -std::numeric_limits<double>::infinity();
        for (int m = 0; m < 4 && s.reason.empty(); ++m) {
          e.u[m] = s.v[m].u;
          e.vertex_margin[m] = vertex_margin(cc.at[m], e.u[m], U);
          e.margin = std::min(e.margin, e.vertex_margin[m]);
          if (!(e.vertex_margin[m] > o.min_margin) && e.reason.empty())
            e.reason = "R_{" + std::to_string(i) + "," + std::to_string(j) + "} " + to_string(l) + ": U_" +
                       std::to_string(m) + " is empty (best margin " + std::to_string(s.v[m].best_margin) + ")";
        }
        e.feasible = e.reason.empty();
        t.entries.push_back(std::move(e));
      }
  return t;
}

}  // namespace hfc::formation
