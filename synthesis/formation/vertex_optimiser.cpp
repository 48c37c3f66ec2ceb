#include "synthesis/formation/vertex_optimiser.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlopt.hpp>
#include <stdexcept>

namespace hfc::formation {
namespace {

// A smooth problem both solvers read: variables z; velocity blocks z[b .. b+dim)
// for b in `blocks`; objective f(z) = w'z + sum_b q_b |u_b|^2; sparse linear
// constraints a_k'z + b_k <= 0; for a ball bound |u_b|^2 - v^2 <= 0 for every
// block; variable bounds lo <= z <= hi. Many independent vertex problems can be
// stacked into one (block-separable: each keeps its own optimum), which spares
// Ipopt its per-call set-up.
struct Term {
  int index;
  double coef;
};
struct Linear {
  std::vector<Term> terms;
  double b = 0;
};
struct SmoothProblem {
  int n = 0;
  Eigen::VectorXd w, lo, hi, start;
  int dim = 2;
  std::vector<int> blocks;
  std::vector<double> q;  // per block
  std::vector<Linear> linear;
  bool ball = false;
  double v = 1;
  int m() const { return static_cast<int>(linear.size() + (ball ? blocks.size() : 0)); }
  int nnz_jac() const {
    int k = ball ? dim * static_cast<int>(blocks.size()) : 0;
    for (const auto& l : linear) k += static_cast<int>(l.terms.size());
    return k;
  }
};

double objective(const SmoothProblem& P, const double* z, double* grad) {
  double f = 0;
  for (int i = 0; i < P.n; ++i) {
    f += P.w[i] * z[i];
    if (grad) grad[i] = P.w[i];
  }
  for (std::size_t k = 0; k < P.blocks.size(); ++k)
    for (int i = P.blocks[k]; i < P.blocks[k] + P.dim; ++i) {
      f += P.q[k] * z[i] * z[i];
      if (grad) grad[i] += 2 * P.q[k] * z[i];
    }
  return f;
}

void constraints(const SmoothProblem& P, const double* z, double* g) {
  std::size_t k = 0;
  for (; k < P.linear.size(); ++k) {
    g[k] = P.linear[k].b;
    for (const Term& t : P.linear[k].terms) g[k] += t.coef * z[t.index];
  }
  if (P.ball)
    for (int b : P.blocks) {
      g[k] = -P.v * P.v;
      for (int i = 0; i < P.dim; ++i) g[k] += z[b + i] * z[b + i];
      ++k;
    }
}

// Jacobian entries in a fixed order: the linear terms, then dim per ball.
void jacobian(const SmoothProblem& P, const double* z, int* rows, int* cols, double* values) {
  int e = 0, k = 0;
  for (; k < static_cast<int>(P.linear.size()); ++k)
    for (const Term& t : P.linear[k].terms) {
      if (rows) rows[e] = k, cols[e] = t.index;
      if (values) values[e] = t.coef;
      ++e;
    }
  if (P.ball)
    for (int b : P.blocks) {
      for (int i = 0; i < P.dim; ++i) {
        if (rows) rows[e] = k, cols[e] = b + i;
        if (values) values[e] = 2 * z[b + i];
        ++e;
      }
      ++k;
    }
}

Eigen::VectorXd run_nlopt(const SmoothProblem& P, nlopt::algorithm algorithm, std::vector<double> z,
                          bool& stalled) {
  nlopt::opt opt(algorithm, P.n);
  opt.set_lower_bounds(std::vector<double>(P.lo.data(), P.lo.data() + P.n));
  opt.set_upper_bounds(std::vector<double>(P.hi.data(), P.hi.data() + P.n));
  opt.set_min_objective(
      [](unsigned, const double* z, double* g, void* d) { return objective(*static_cast<const SmoothProblem*>(d), z, g); },
      const_cast<SmoothProblem*>(&P));
  opt.add_inequality_mconstraint(
      [](unsigned, double* g, unsigned n, const double* z, double* jac, void* d) {
        const auto& Pr = *static_cast<const SmoothProblem*>(d);
        constraints(Pr, z, g);
        if (!jac) return;
        std::fill(jac, jac + n * Pr.m(), 0.0);
        std::vector<int> r(Pr.nnz_jac()), c(Pr.nnz_jac());
        std::vector<double> v(Pr.nnz_jac());
        jacobian(Pr, z, r.data(), c.data(), v.data());
        for (std::size_t e = 0; e < v.size(); ++e) jac[r[e] * n + c[e]] += v[e];
      },
      const_cast<SmoothProblem*>(&P), std::vector<double>(P.m(), 1e-12));
  opt.set_xtol_abs(1e-12);
  opt.set_maxeval(algorithm == nlopt::LD_SLSQP ? 500 : 4000);
  if (algorithm != nlopt::LD_SLSQP) opt.set_initial_step(0.05 * P.v);
  double f = 0;
  stalled = false;
  try {
    opt.optimize(z, f);
  } catch (const nlopt::roundoff_limited&) {
    stalled = true;
  }
  return Eigen::Map<Eigen::VectorXd>(z.data(), P.n);
}

// SLSQP (exact and fast here); where it stalls on round-off, which it does from
// some starts on a linear objective, COBYLA finishes from SLSQP's point.
Eigen::VectorXd solve_nlopt(const SmoothProblem& P) {
  bool stalled = false;
  Eigen::VectorXd z = run_nlopt(P, nlopt::LD_SLSQP, std::vector<double>(P.start.data(), P.start.data() + P.n), stalled);
  if (stalled) z = run_nlopt(P, nlopt::LN_COBYLA, std::vector<double>(z.data(), z.data() + P.n), stalled);
  return z;
}

class IpoptAdapter : public Ipopt::TNLP {
 public:
  explicit IpoptAdapter(const SmoothProblem& P) : P_(P), z_(P.start) {}
  const Eigen::VectorXd& solution() const { return z_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = P_.n;
    m = P_.m();
    nnz_jac = P_.nnz_jac();
    nnz_h = P_.dim * static_cast<int>(P_.blocks.size());  // the Lagrangian's Hessian is diagonal in the u's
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
    constraints(P_, x, g);
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* rows,
                  Ipopt::Index* cols, Ipopt::Number* values) override {
    jacobian(P_, x, values ? nullptr : rows, values ? nullptr : cols, values);
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols,
              Ipopt::Number* values) override {
    const std::size_t nb = P_.blocks.size(), nl = P_.linear.size();
    const int d = P_.dim;
    for (std::size_t k = 0; k < nb; ++k)
      for (int i = 0; i < d; ++i) {
        if (!values) {
          rows[d * k + i] = cols[d * k + i] = P_.blocks[k] + i;
        } else {
          values[d * k + i] = 2 * (obj_factor * P_.q[k] + (P_.ball ? lambda[nl + k] : 0.0));
        }
      }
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
Eigen::VectorXd project_into(VelocityBound::Kind kind, double v_max, Eigen::VectorXd u) {
  if (kind == VelocityBound::Kind::Ball) {
    if (u.norm() > v_max) u *= v_max / u.norm();
  } else {
    u = u.cwiseMax(-v_max).cwiseMin(v_max);
  }
  return u;
}
Eigen::Vector2d project_into(const VelocityBound& U, const Eigen::Vector2d& u) {
  return project_into(U.kind, U.v_max, Eigen::VectorXd(u));
}

Eigen::Matrix2d rotation(double a) {
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R;
}

}  // namespace

std::string to_string(Solver s) { return s == Solver::Ipopt ? "ipopt" : "nlopt"; }

namespace {

// c'u (+ coefficient v_coef on the margin variable at index t_index) + b <= 0.
Linear velocity_row(const Eigen::VectorXd& c, int first, double b, int t_index = -1, double v_coef = 0) {
  Linear l{{}, b};
  for (int i = 0; i < c.size(); ++i) l.terms.push_back({first + i, c[i]});
  if (t_index >= 0) l.terms.push_back({t_index, v_coef});
  return l;
}

// n variables in [-v, v], zero objective and start, velocity blocks of size d.
SmoothProblem box_bounded_problem(int n, int d, double v, bool ball) {
  SmoothProblem P;
  P.dim = d;
  P.n = n;
  P.w = Eigen::VectorXd::Zero(n);
  P.lo = Eigen::VectorXd::Constant(n, -v);
  P.hi = Eigen::VectorXd::Constant(n, v);
  P.start = Eigen::VectorXd::Zero(n);
  P.ball = ball;
  P.v = v;
  return P;
}

double linear_margin(const LinearVertexTask& t, const Eigen::VectorXd& u, VelocityBound::Kind kind, double v) {
  const bool inside = kind == VelocityBound::Kind::Ball ? u.norm() <= v * (1 + 1e-9) : u.cwiseAbs().maxCoeff() <= v * (1 + 1e-9);
  if (!inside) return -std::numeric_limits<double>::infinity();
  double m = std::numeric_limits<double>::infinity();
  for (const auto& c : t.c) m = std::min(m, -c.dot(u) / v);
  return m;
}

}  // namespace

namespace {

// What the stacked core returns per task: the result and the stage-1 point.
struct StackedResult {
  LinearVertexResult r;
  Eigen::VectorXd u1;
};

// Stage 1 (max t subject to c_k'u + t v <= 0, u in U) and stage 2 (the
// secondary objective keeping (1 - slack) of the margin) for many vertices,
// stacked into one problem per stage.
std::vector<StackedResult> solve_stacked(const std::vector<LinearVertexTask>& tasks, VelocityBound::Kind kind, double v, int dim,
                                         const VertexOptions& o) {
  // SLSQP's dense quasi-Newton steps grow with the cube of the size: NLopt
  // solves the vertices one by one; Ipopt (sparse) takes them stacked.
  if (o.solver == Solver::NLopt && tasks.size() > 1) {
    std::vector<StackedResult> out;
    for (const LinearVertexTask& t : tasks) out.push_back(solve_stacked({t}, kind, v, dim, o).front());
    return out;
  }
  // Ipopt: stacked, but in chunks: its per-call set-up favours stacking, its
  // linear algebra on tens of thousands of constraints does not.
  constexpr std::size_t kChunk = 48;
  if (tasks.size() > kChunk) {
    std::vector<StackedResult> out;
    for (std::size_t a = 0; a < tasks.size(); a += kChunk) {
      const std::vector<LinearVertexTask> part(tasks.begin() + a, tasks.begin() + std::min(tasks.size(), a + kChunk));
      const auto r = solve_stacked(part, kind, v, dim, o);
      out.insert(out.end(), r.begin(), r.end());
    }
    return out;
  }
  const int N = static_cast<int>(tasks.size()), d = dim, s1 = dim + 1;
  const bool ball = kind == VelocityBound::Kind::Ball;
  SmoothProblem P = box_bounded_problem(s1 * N, d, v, ball);
  for (int p = 0; p < N; ++p) {
    const int b = s1 * p;
    P.blocks.push_back(b);
    P.q.push_back(0.0);
    P.w[b + d] = -1;
    P.lo[b + d] = -2;
    P.hi[b + d] = 2;
    P.start[b + d] = -1;  // u = 0, t = -1 is feasible
    for (const auto& c : tasks[p].c) P.linear.push_back(velocity_row(c, b, 0.0, b + d, v));
  }
  const Eigen::VectorXd z = solve(P, o.solver);
  std::vector<StackedResult> stacked(N);
  SmoothProblem Q = box_bounded_problem(d * N, d, v, ball);
  std::vector<double> t_min(N, 0.0);
  for (int p = 0; p < N; ++p) {
    LinearVertexResult& s = stacked[p].r;
    s.u = project_into(kind, v, z.segment(s1 * p, d));
    stacked[p].u1 = s.u;
    s.best_margin = linear_margin(tasks[p], s.u, kind, v);
    const int b = d * p;
    Q.blocks.push_back(b);
    // Start strictly inside: scaled by (1 - slack/2) the stage-1 point keeps
    // its margin above t_min and leaves the ball, where SLSQP can stall.
    Q.start.segment(b, d) = (1 - 0.5 * o.secondary_slack) * s.u;
    const bool go = s.best_margin > o.min_margin;
    t_min[p] = go ? (1 - o.secondary_slack) * s.best_margin : 0.0;
    Q.q.push_back(go && tasks[p].least_speed ? 1.0 : 0.0);
    if (go && !tasks[p].least_speed) Q.w.segment(b, d) = -tasks[p].progress;
    if (go)
      for (const auto& c : tasks[p].c) Q.linear.push_back(velocity_row(c, b, t_min[p] * v));
  }
  const Eigen::VectorXd y = solve(Q, o.solver);
  for (int p = 0; p < N; ++p) {
    LinearVertexResult& s = stacked[p].r;
    if (s.best_margin > o.min_margin) {
      const Eigen::VectorXd u2 = project_into(kind, v, y.segment(d * p, d));
      if (linear_margin(tasks[p], u2, kind, v) >= t_min[p] * (1 - 1e-6)) s.u = u2;  // else keep the stage-1 point
    }
    s.margin = linear_margin(tasks[p], s.u, kind, v);
    s.feasible = s.margin > o.min_margin;
  }
  return stacked;
}

}  // namespace

// Constraint generation: a vertex's task carries every sampled normal of its
// facets (up to ~100 in 3-D), but only a few are active at the optimum. Each
// task starts with a spread subset; after a solve, a task whose stage-1 point
// does not keep the relaxed margin under all its constraints, or whose final
// point loses more than stage 2 allows, gets its violated constraints added
// and is solved again. A relaxation's optimum that is feasible for the whole
// set is optimal for it, so the result is the full problem's (the loop ends:
// each round adds at least one constraint to every task it repeats, and a task
// with all its constraints is not repeated).
std::vector<LinearVertexResult> solve_linear_vertex_tasks(const std::vector<LinearVertexTask>& tasks,
                                                          VelocityBound::Kind kind, double v, int dim,
                                                          const VertexOptions& o) {
  constexpr std::size_t kInitial = 8;  // constraints per task in the first round
  const double tol = 1e-9 * v;
  std::vector<std::vector<std::size_t>> in(tasks.size());
  std::vector<std::vector<bool>> used(tasks.size());
  // The first subset: the most spread-out directions (farthest-point
  // sampling on the unit normals), which are the swept sets' extremes.
  for (std::size_t p = 0; p < tasks.size(); ++p) {
    const auto& c = tasks[p].c;
    const std::size_t n = c.size();
    used[p].assign(n, false);
    if (n == 0) continue;
    std::vector<double> closest(n, -2.0);  // max cosine to a chosen direction
    std::size_t next = 0;
    for (std::size_t pick = 0; pick < std::min(n, kInitial); ++pick) {
      in[p].push_back(next), used[p][next] = true;
      const Eigen::VectorXd a = c[next].normalized();
      std::size_t best = n;
      for (std::size_t k = 0; k < n; ++k) {
        if (used[p][k]) continue;
        closest[k] = std::max(closest[k], a.dot(c[k].normalized()));
        if (best == n || closest[k] < closest[best]) best = k;
      }
      if (best == n) break;
      next = best;
    }
  }
  std::vector<LinearVertexResult> out(tasks.size());
  std::vector<std::size_t> pending(tasks.size());
  for (std::size_t p = 0; p < tasks.size(); ++p) pending[p] = p;
  while (!pending.empty()) {
    std::vector<LinearVertexTask> reduced;
    for (std::size_t p : pending) {
      LinearVertexTask t{{}, tasks[p].progress, tasks[p].least_speed};
      for (std::size_t k : in[p]) t.c.push_back(tasks[p].c[k]);
      reduced.push_back(std::move(t));
    }
    const std::vector<StackedResult> r = solve_stacked(reduced, kind, v, dim, o);
    std::vector<std::size_t> again;
    for (std::size_t q = 0; q < pending.size(); ++q) {
      const std::size_t p = pending[q];
      const LinearVertexResult& s = r[q].r;
      // The relaxed optimum t' bounds the full one from above; the stage-1
      // point must keep it, and the final point the stage-2 floor, under every constraint.
      const bool go = s.best_margin > o.min_margin;
      const double floor1 = s.best_margin * v, floor2 = go ? (1 - o.secondary_slack) * s.best_margin * v : -INFINITY;
      bool added = false;
      for (std::size_t k = 0; k < tasks[p].c.size(); ++k) {
        if (used[p][k]) continue;
        const double c1 = tasks[p].c[k].dot(r[q].u1), c2 = tasks[p].c[k].dot(s.u);
        if (c1 + floor1 > tol || (go && c2 + floor2 > tol)) in[p].push_back(k), used[p][k] = added = true;
      }
      if (added) {
        again.push_back(p);
      } else {
        out[p] = s;
        out[p].best_margin = linear_margin(tasks[p], r[q].u1, kind, v);
      }
    }
    pending = std::move(again);
  }
  // The margins over every constraint (the reduced solve reported them over its subset).
  for (std::size_t p = 0; p < tasks.size(); ++p) {
    out[p].margin = linear_margin(tasks[p], out[p].u, kind, v);
    out[p].feasible = out[p].margin > o.min_margin;
  }
  return out;
}

namespace {

struct VertexTask {
  const std::vector<VertexConstraint>* cs;
  Eigen::Vector2d progress;
  bool least_speed;
};

std::vector<VertexSolution> solve_tasks(const std::vector<VertexTask>& tasks, const VelocityBound& U,
                                        const VertexOptions& o) {
  std::vector<LinearVertexTask> generic;
  for (const VertexTask& t : tasks) {
    LinearVertexTask g{{}, t.progress, t.least_speed};
    for (const auto& k : *t.cs) g.c.push_back(k.c);
    generic.push_back(std::move(g));
  }
  const auto r = solve_linear_vertex_tasks(generic, U.kind, U.v_max, 2, o);
  std::vector<VertexSolution> out(r.size());
  for (std::size_t p = 0; p < r.size(); ++p) {
    out[p].u = r[p].u;
    out[p].best_margin = r[p].best_margin;
    out[p].margin = vertex_margin(*tasks[p].cs, out[p].u, U);
    out[p].feasible = out[p].margin > o.min_margin;
  }
  return out;
}

}  // namespace

VertexSolution optimise_vertex(const std::vector<VertexConstraint>& cs, const VelocityBound& U,
                               const Eigen::Vector2d& progress, bool least_speed, const VertexOptions& o) {
  return solve_tasks({{&cs, progress, least_speed}}, U, o).front();
}

VertexTable optimise_vertex_table(const PolarPartition& p, const VelocityBound& U, const VertexOptions& o) {
  if (!(U.v_max > 0) || !std::isfinite(U.v_max)) throw std::invalid_argument("v_max must be a positive finite speed");
  // A ball bound is rotation invariant, and the cells of a ring are rotated
  // copies of its first sector (the constraints do not depend on the ring
  // either, except ring 1 whose inner arc is a point): solve sector 1 of ring 1
  // and of ring 2 once per label, then rotate. A box bound is solved cell by cell.
  const bool symmetric = U.kind == VelocityBound::Kind::Ball;
  struct Job {
    CellIndex solved_as;  // the cell actually optimised
    CellIndex cell;
    ControlLabel label;
  };
  std::vector<Job> jobs;
  std::vector<std::pair<CellIndex, ControlLabel>> solved;  // distinct cells to optimise
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j)
      for (ControlLabel l : kAllLabels) {
        const CellIndex c{i, j};
        if (!label_allowed(p, c, l)) continue;
        const CellIndex as = symmetric ? CellIndex{std::min(i, 2), 1} : c;
        jobs.push_back({as, c, l});
        if (std::find(solved.begin(), solved.end(), std::make_pair(as, l)) == solved.end()) solved.emplace_back(as, l);
      }
  // One stacked problem for every vertex of every distinct cell.
  std::vector<CellConstraints> constraints_of;
  for (const auto& [c, l] : solved) constraints_of.push_back(cell_constraints(p, c, l));
  std::vector<VertexTask> tasks;
  for (std::size_t k = 0; k < solved.size(); ++k)
    if (constraints_of[k].infeasible_reason.empty())
      for (int m = 0; m < 4; ++m)
        tasks.push_back({&constraints_of[k].at[m], progress_direction(p, solved[k].first, solved[k].second),
                         solved[k].second == ControlLabel::C0});
  const std::vector<VertexSolution> sol = tasks.empty() ? std::vector<VertexSolution>{} : solve_tasks(tasks, U, o);

  VertexTable t{p, U, {}};
  for (const Job& job : jobs) {
    std::size_t k = 0, first = 0;
    for (; solved[k] != std::make_pair(job.solved_as, job.label); ++k)
      if (constraints_of[k].infeasible_reason.empty()) first += 4;
    const CellConstraints cc = cell_constraints(p, job.cell, job.label);
    CellLabelEntry e{job.cell, job.label, {}, {}, std::numeric_limits<double>::infinity(), false,
               constraints_of[k].infeasible_reason};
    if (!e.reason.empty()) e.margin = -std::numeric_limits<double>::infinity();
    const Eigen::Matrix2d R = rotation(p.theta(job.cell.sector) - p.theta(job.solved_as.sector));
    for (int m = 0; m < 4 && e.reason.empty(); ++m) {
      e.u[m] = project_into(U, R * sol[first + m].u);
      e.vertex_margin[m] = vertex_margin(cc.at[m], e.u[m], U);
      e.margin = std::min(e.margin, e.vertex_margin[m]);
      if (!(e.vertex_margin[m] > o.min_margin) && e.reason.empty())
        e.reason = "R_{" + std::to_string(job.cell.ring) + "," + std::to_string(job.cell.sector) + "} " +
             to_string(job.label) + ": U_" + std::to_string(m) + " is empty (best margin " +
             std::to_string(sol[first + m].best_margin) + ")";
  }
    e.feasible = e.reason.empty();
    t.entries.push_back(std::move(e));
  }
  return t;
}

VertexTable3 optimise_vertex_table_3d(const SphericalPartition& p, const VelocityBound& U, const VertexOptions& o,
                                      int facet_samples_per_axis) {
  if (!(U.v_max > 0) || !std::isfinite(U.v_max)) throw std::invalid_argument("v_max must be a positive finite speed");
  // As in 2-D: with a ball bound a cell is the rotation about the vertical of
  // sector 1's, and rings >= 2 share their constraints; solve those once.
  // For a ball bound the problem is invariant under rotations about the
  // vertical axis, the reflection z -> -z (cone k <-> cone n_phi + 1 - k,
  // C_phi^+ <-> C_phi^-, m_phi flipped), and the reflection through the
  // mid-plane of a sector (C_theta^+ <-> C_theta^-, m_theta flipped); rings
  // >= 2 are alike. So only sector 1 of rings 1-2, the upper half of the cones
  // and one of C_theta^+- are optimised; every other entry is an exact image
  // of one of them, and every entry's margin is then judged exactly on its own
  // cell. A box bound is solved cell by cell.
  const bool symmetric = U.kind == VelocityBound::Kind::Ball;
  struct Canonical {
    SphericalCellIndex cell;
    Label3 label;
    bool flip_phi = false, flip_theta = false;
  };
  auto canonical = [&](const SphericalCellIndex& c, Label3 l) {
    if (!symmetric) return Canonical{c, l};
    Canonical k{{std::min(c.ring, 2), 1, c.cone}, l};
    if (c.cone > p.cones() + 1 - c.cone) {
      k.flip_phi = true;
      k.cell.cone = p.cones() + 1 - c.cone;
      if (l == Label3::CphiPlus) k.label = Label3::CphiMinus;
      else if (l == Label3::CphiMinus) k.label = Label3::CphiPlus;
    }
    if (k.label == Label3::CthetaMinus) k.flip_theta = true, k.label = Label3::CthetaPlus;
    return k;
  };
  std::vector<std::pair<SphericalCellIndex, Label3>> solved;  // distinct cells to optimise
  std::vector<CellConstraints3> constraints_of;
  struct Job {
    SphericalCellIndex cell;
    Label3 label;
    Canonical as;
    std::size_t solved_as;  // index into `solved`
  };
  std::vector<Job> jobs;
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j)
      for (int k = 1; k <= p.cones(); ++k)
        for (Label3 l : kAllLabels3) {
          const SphericalCellIndex c{i, j, k};
          if (!label_allowed(p, c, l)) continue;
          const Canonical as = canonical(c, l);
          const auto key = std::make_pair(as.cell, as.label);
          auto it = std::find(solved.begin(), solved.end(), key);
          if (it == solved.end()) {
            solved.push_back(key);
            constraints_of.push_back(cell_constraints(p, key.first, key.second));
            it = solved.end() - 1;
          }
          jobs.push_back({c, l, as, static_cast<std::size_t>(it - solved.begin())});
        }
  std::vector<LinearVertexTask> tasks;
  for (std::size_t q = 0; q < solved.size(); ++q)
    for (int m = 0; m < 8; ++m) {
      LinearVertexTask t{{}, progress_direction(p, solved[q].first, solved[q].second), solved[q].second == Label3::C0};
      for (const auto& f : constraints_of[q].at[m])
        for (const auto& n : facet_samples(f, facet_samples_per_axis)) t.c.push_back(n);
      tasks.push_back(std::move(t));
    }
  const auto sol = solve_linear_vertex_tasks(tasks, U.kind, U.v_max, 3, o);

  // The image of a canonical solution: reflect within sector 1 of the
  // canonical cell, then rotate to the cell's sector.
  const double mid = p.theta(1) + 0.5 * (p.theta(2) - p.theta(1));
  const Eigen::Vector3d sector_normal(-std::sin(mid), std::cos(mid), 0.0);
  const Eigen::Matrix3d mirror_theta = Eigen::Matrix3d::Identity() - 2 * sector_normal * sector_normal.transpose();
  const Eigen::Matrix3d mirror_phi = Eigen::Vector3d(1, 1, -1).asDiagonal();
  VertexTable3 t{p, U, {}};
  for (const Job& job : jobs) {
    const SphericalCellIndex c = job.cell;
    const std::size_t q = job.solved_as;
    Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
    T.topLeftCorner<2, 2>() = rotation(p.theta(c.sector) - p.theta(job.as.cell.sector));
    if (job.as.flip_phi) T = T * mirror_phi;
    if (job.as.flip_theta) T = T * mirror_theta;
    const CellConstraints3 cc = cell_constraints(p, c, job.label);
    CellLabelEntry3 e{c, job.label, {}, {}, std::numeric_limits<double>::infinity(), false, {}};
    for (int m = 0; m < 8; ++m) {
      const int image = m ^ (job.as.flip_phi ? 4 : 0) ^ (job.as.flip_theta ? 2 : 0);  // m = (m_phi m_theta m_r)_2
      e.u[m] = project_into(U.kind, U.v_max, Eigen::VectorXd(T * sol[8 * q + static_cast<std::size_t>(image)].u));
      e.vertex_margin[m] = vertex_margin(cc.at[m], e.u[m], U.kind, U.v_max);
      e.margin = std::min(e.margin, e.vertex_margin[m]);
      if (!(e.vertex_margin[m] > o.min_margin) && e.reason.empty())
        e.reason = "R_{" + std::to_string(c.ring) + "," + std::to_string(c.sector) + "," + std::to_string(c.cone) + "} " +
                   to_string(job.label) + ": U_" + std::to_string(m) + " is empty (exact margin " +
                   std::to_string(e.vertex_margin[m]) + ")";
    }
    e.feasible = e.reason.empty();
    t.entries.push_back(std::move(e));
  }
  return t;
}

}  // namespace hfc::formation

namespace hfc::formation {

JointTable optimise_jointly(const PolarPartition& p, const VelocityBound& U, const VertexOptions& o,
                            const std::function<ControlLabel(const CellIndex&)>& label_of) {
  // Physical vertices: the centre (ring_curve 1), and (r_i, theta_j) for i = 2..rings+1.
  std::vector<SharedVertex> vs;
  vs.push_back({1, 1, {}});
  for (int i = 2; i <= p.rings() + 1; ++i)
    for (int j = 1; j <= p.sectors(); ++j) vs.push_back({i, j, {}});
  auto index_of = [&](int i, int j) {
    if (i == 1) return 0;
    if (j > p.sectors()) j -= p.sectors();
    return 1 + (i - 2) * p.sectors() + (j - 1);
  };
  std::vector<std::vector<VertexConstraint>> conditions(vs.size());
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) {
      const CellIndex c{i, j};
      const ControlLabel l = label_of(c);
      const CellConstraints cc = cell_constraints(p, c, l);
      for (int m = 0; m < 4; ++m) {
        const int k = index_of(i + (m & 1), j + ((m >> 1) & 1));
        vs[k].incident.emplace_back(c, m);
        conditions[k].insert(conditions[k].end(), cc.at[m].begin(), cc.at[m].end());
      }
    }
  std::vector<LinearVertexTask> tasks;
  for (std::size_t k = 0; k < vs.size(); ++k) {
    LinearVertexTask t{{}, Eigen::Vector2d::Zero(), true};
    for (const auto& q : conditions[k]) t.c.push_back(q.c);
    tasks.push_back(std::move(t));
  }
  const auto sol = solve_linear_vertex_tasks(tasks, U.kind, U.v_max, 2, o);
  JointTable out;
  for (std::size_t k = 0; k < vs.size(); ++k) {
    vs[k].u = sol[k].u;
    vs[k].margin = sol[k].best_margin;
    vs[k].feasible = sol[k].feasible;
    out.infeasible += !vs[k].feasible;
  }
  out.vertices = std::move(vs);
  return out;
}

JointTable3 optimise_jointly_3d(const SphericalPartition& p, const VelocityBound& U, const VertexOptions& o,
                                const std::function<Label3(const SphericalCellIndex&)>& label_of, int facet_samples_per_axis) {
  if (!(U.v_max > 0) || !std::isfinite(U.v_max)) throw std::invalid_argument("v_max must be a positive finite speed");
  // Group every cell's local vertices by position (quantised far below any
  // cell size), so coincident ones are one physical vertex.
  const double quantum = 1e-9 * p.horizon_radius();
  std::map<std::array<long long, 3>, std::size_t> group_of;
  std::vector<SharedVertex3> vs;
  std::vector<CellConstraints3> constraints;  // per cell, ring-major
  auto cell_number = [&](const SphericalCellIndex& c) {
    return static_cast<std::size_t>(((c.ring - 1) * p.sectors() + (c.sector - 1)) * p.cones() + (c.cone - 1));
  };
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j)
      for (int k = 1; k <= p.cones(); ++k) {
        const SphericalCellIndex c{i, j, k};
        constraints.push_back(cell_constraints(p, c, label_of(c)));
        for (int m = 0; m < 8; ++m) {
          const Eigen::Vector3d x = p.vertex(c, m);
          const std::array<long long, 3> key = {std::llround(x.x() / quantum), std::llround(x.y() / quantum), std::llround(x.z() / quantum)};
          auto [it, fresh] = group_of.emplace(key, vs.size());
          if (fresh) vs.push_back({x, {}});
          vs[it->second].incident.emplace_back(c, m);
        }
      }
  std::vector<LinearVertexTask> tasks;
  for (const SharedVertex3& v : vs) {
    LinearVertexTask t{{}, Eigen::Vector3d::Zero(), true};
    for (const auto& [c, m] : v.incident)
      for (const auto& f : constraints[cell_number(c)].at[static_cast<std::size_t>(m)])
        for (const auto& n : facet_samples(f, facet_samples_per_axis)) t.c.push_back(n);
    tasks.push_back(std::move(t));
  }
  const auto sol = solve_linear_vertex_tasks(tasks, U.kind, U.v_max, 3, o);
  JointTable3 out;
  for (std::size_t q = 0; q < vs.size(); ++q) {
    SharedVertex3& v = vs[q];
    v.u = project_into(U.kind, U.v_max, sol[q].u);
    v.margin = std::numeric_limits<double>::infinity();
    for (const auto& [c, m] : v.incident)
      v.margin = std::min(v.margin, vertex_margin(constraints[cell_number(c)].at[static_cast<std::size_t>(m)], v.u, U.kind, U.v_max));
    v.feasible = v.margin > o.min_margin;
    out.infeasible += !v.feasible;
  }
  out.vertices = std::move(vs);
  return out;
}

}  // namespace hfc::formation
