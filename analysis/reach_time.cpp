#include "analysis/reach_time.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

namespace hfc::formation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A box in the cell's local coordinates (lambda_r, lambda_theta) of Theorem 1.
struct LambdaBox {
  double r0 = 0, r1 = 1, t0 = 0, t1 = 1;
};

// The box of the cell widened by the band past its exit edge: beyond it the estimate is at least b from the
// cell (PolarPartition::distance_to_cell: past a radial edge at radius rho >= r_i the wedge distance is
// rho sin(excess) >= r_i sin(excess)). nullopt if the band cannot be reached within the sector's reach.
std::optional<LambdaBox> widened_box(const PolarPartition& p, const CellIndex& c, ControlLabel l, double b) {
  LambdaBox box;
  const std::optional<Edge> exit = exit_edge(l);
  if (!exit || b == 0) return box;
  const double w = p.ring_width(), inner = p.r(c.ring);
  switch (*exit) {
    case Edge::RMinus: box.r0 = -std::min(b, inner) / w; break;
    case Edge::RPlus: box.r1 = 1 + b / w; break;
    case Edge::ThetaPlus:
    case Edge::ThetaMinus: {
      if (!(b < inner)) return std::nullopt;
      const double t = std::asin(b / inner) / p.sector_width();
      (*exit == Edge::ThetaPlus ? box.t1 : box.t0) = *exit == Edge::ThetaPlus ? 1 + t : -t;
      break;
    }
  }
  return box;
}

// The extent along d of the annulus sector a box covers: d'x = rho cos(alpha - delta) is linear in rho and
// has its extremes in alpha at the ends or at alpha = delta, delta + pi.
double extent(const PolarPartition& p, const CellIndex& c, const LambdaBox& box, double delta) {
  const double w = p.ring_width(), dt = p.sector_width();
  const double rho0 = std::max(0.0, p.r(c.ring) + box.r0 * w), rho1 = p.r(c.ring) + box.r1 * w;
  const double a0 = p.theta(c.sector) + box.t0 * dt, a1 = p.theta(c.sector) + box.t1 * dt;
  double lo = kInf, hi = -kInf;
  auto take = [&](double rho, double a) {
    const double v = rho * std::cos(a - delta);
    lo = std::min(lo, v), hi = std::max(hi, v);
  };
  for (double rho : {rho0, rho1}) {
    take(rho, a0), take(rho, a1);
    for (double a : {delta, delta + M_PI}) {
      const double k = std::ceil((a0 - a) / (2 * M_PI));  // a + 2 pi k, the first at or after a0
      if (const double in = a + 2 * M_PI * k; in <= a1) take(rho, in);
    }
  }
  return hi - lo;
}

// min over d of extent_d(box) / min_m d'u(v_m): the time to leave the box (A). Over the whole box the flown
// field is a convex combination of the cell's own vertex values (inside by eq. 4.4; past the cell the flight
// module evaluates it at the clamped local coordinates, PolarPartition::local_coordinates_clamped).
double leave_time(const PolarPartition& p, const CellLabelEntry& e, const LambdaBox& box, int directions) {
  double best = kInf;
  for (int k = 0; k < directions; ++k) {
    const double delta = 2 * M_PI * k / directions;
    const Eigen::Vector2d d(std::cos(delta), std::sin(delta));
    double m = kInf;
    for (const Eigen::Vector2d& u : e.u) m = std::min(m, d.dot(u));
    if (m > 0) best = std::min(best, extent(p, e.cell, box, delta) / m);
  }
  return best;
}

bool inside(const LambdaBox& b, const Eigen::Vector2d& l) { return l.x() >= b.r0 && l.x() <= b.r1 && l.y() >= b.t0 && l.y() <= b.t1; }

// B: the flown field integrated from a 3 x 3 grid of starts in the cell until it leaves the box; the longest time.
double simulated_leave_time(const PolarPartition& p, const CellLabelEntry& e, const LambdaBox& box, double limit_s, double& step_s) {
  const std::array<Eigen::Vector2d, 4>& u = e.u;
  auto f = [&](const Eigen::Vector2d& x) { return interpolate_flown(p, e.cell, u, x); };
  step_s = std::min(0.01, limit_s / 200);
  double longest = 0;
  for (double lr : {0.05, 0.5, 0.95})
    for (double lt : {0.05, 0.5, 0.95}) {
      const double rho = p.r(e.cell.ring) + lr * p.ring_width(), a = p.theta(e.cell.sector) + lt * p.sector_width();
      Eigen::Vector2d x(rho * std::cos(a), rho * std::sin(a));
      double t = 0;
      while (inside(box, p.local_coordinates(e.cell, x)) && t <= 2 * limit_s) {
        const Eigen::Vector2d k1 = f(x), k2 = f(x + 0.5 * step_s * k1), k3 = f(x + 0.5 * step_s * k2), k4 = f(x + step_s * k3);
        x += step_s / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        t += step_s;
      }
      longest = std::max(longest, t);
    }
  return longest;
}

void check_band(double band_m) {
  if (!(band_m >= 0) || !std::isfinite(band_m)) throw std::invalid_argument("reach time: band_m must be finite and >= 0, got " + std::to_string(band_m));
}

}  // namespace

EntryExitTime entry_exit_time(const PolarPartition& p, const CellLabelEntry& e, double band_m, int directions) {
  check_band(band_m);
  if (directions < 4) throw std::invalid_argument("reach time: directions must be at least 4, got " + std::to_string(directions));
  EntryExitTime out;
  if (!e.feasible || !exit_edge(e.label)) return out;
  out.in_cell_s = leave_time(p, e, LambdaBox{}, directions);
  if (const auto box = widened_box(p, e.cell, e.label, band_m)) out.confirmed_s = leave_time(p, e, *box, directions);
  return out;
}

ReachTimeBound reach_time_bound(const des::DecisionTable& s, const des::CellGraph& g, const VertexTable& table, double tau_d_s, double smoothing_s,
                                double band_m, const Eigen::Vector2d& leader_m, int directions) {
  for (const auto& [name, v] : {std::pair<const char*, double>{"tau_d_s", tau_d_s}, {"smoothing_s (Delta t)", smoothing_s}})
    if (!(v >= 0) || !std::isfinite(v)) throw std::invalid_argument(std::string("reach time: ") + name + " must be finite and >= 0, got " + std::to_string(v));
  check_band(band_m);
  const PolarPartition& p = table.partition;
  if (static_cast<int>(g.names.size()) != p.cell_count())
    throw std::invalid_argument("reach time: the cell graph has " + std::to_string(g.names.size()) + " cells, the vertex table's partition " +
                                std::to_string(p.cell_count()));
  std::map<std::string, CellIndex> cell_of;
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) cell_of[des::region_name(CellIndex{i, j})] = {i, j};
  for (const std::string& n : g.names)
    if (!cell_of.count(n)) throw std::invalid_argument("reach time: the cell graph's region " + n + " is not in the partition");
  std::map<std::pair<int, int>, const CellLabelEntry*> entry;
  for (const CellLabelEntry& e : table.entries)
    if (e.feasible) entry[{e.cell.ring * 100000 + e.cell.sector, static_cast<int>(e.label)}] = &e;

  if (!leader_m.allFinite()) throw std::invalid_argument("reach time: the leader's position is not finite");
  // The leader sits at a fixed point of the partition frame (the frame is centred on the desired position,
  // which moves with it); the flight module raises the alarm only in its sector, outside its ring, and
  // never when it is beyond the horizon (its ring is then clamped to the outermost).
  const bool leader_inside = leader_m.norm() < p.horizon_radius() * (1 - 1e-9);
  const CellIndex leader = leader_inside ? p.cell_of(leader_m) : CellIndex{p.rings(), 0};
  auto alarm_possible = [&](const CellIndex& c) { return leader_inside && c.sector == leader.sector && leader.ring < c.ring; };
  ReachTimeBound out;
  // Per state: its region (-1: a detection element) and, where it commands, the entry's widened-box time.
  const auto n = static_cast<std::size_t>(s.states);
  std::vector<CellIndex> region(n, CellIndex{0, 0});
  std::vector<double> cost(n, 0);
  std::vector<std::string> label_of(n);
  std::map<const CellLabelEntry*, double> memo;
  for (std::size_t x = 0; x < n; ++x) {
    const std::string& name = s.state_names[x];
    const auto it = cell_of.find(name.substr(0, name.find('|')));
    if (it == cell_of.end()) continue;
    region[x] = it->second;
    if (it->second.ring == 1) continue;
    const int cmd = s.command[x];
    if (cmd < 0) continue;
    label_of[x] = s.event_names[static_cast<std::size_t>(cmd)];
    const auto l = parse_label(label_of[x]);
    const auto e = l ? entry.find({it->second.ring * 100000 + it->second.sector, static_cast<int>(*l)}) : entry.end();
    if (e == entry.end()) {
      cost[x] = kInf;
      continue;
    }
    auto [m, fresh] = memo.try_emplace(e->second, 0.0);
    if (fresh) m->second = entry_exit_time(p, *e->second, band_m, directions).confirmed_s;
    cost[x] = m->second;
  }
  auto next_of = [&](std::size_t x, auto&& visit) {
    for (int k = s.offset[x]; k < s.offset[x + 1]; ++k) visit(s.event_names[static_cast<std::size_t>(s.edge_event[static_cast<std::size_t>(k)])],
                                                             s.edge_event[static_cast<std::size_t>(k)], static_cast<std::size_t>(s.edge_next[static_cast<std::size_t>(k)]));
  };

  // Longest time to ring 1 from each state (depth first, memoised; a state on the stack met again is a loop).
  std::vector<double> longest(n, -1);
  std::vector<std::size_t> best_next(n, n);
  std::vector<int> best_event(n, -1);
  std::vector<char> on_stack(n, 0);
  auto name_of = [&](std::size_t x) { return des::region_name(region[x]) + (label_of[x].empty() ? "" : " " + label_of[x]); };
  auto fail = [&](const std::string& why) {
    if (out.unbounded.empty()) out.unbounded = why;
  };
  auto solve = [&](auto&& self, std::size_t x) -> double {
    if (longest[x] >= 0) return longest[x];
    const bool is_region = region[x].ring > 0;
    if (is_region && region[x].ring == 1) return longest[x] = 0;
    if (on_stack[x]) {
      fail("the supervisor can loop outside ring 1 through " + s.state_names[x]);
      return kInf;
    }
    if (is_region && s.command[x] < 0) {
      bool alarm_only = true;  // a region state whose only move is the alarm (taken on entry) is passed through
      next_of(x, [&](const std::string& event, int, std::size_t y) { alarm_only &= event == "C" && region[y].ring > 0; });
      if (!alarm_only || s.offset[x] == s.offset[x + 1]) fail("the region state " + s.state_names[x] + " commands nothing outside ring 1");
    }
    if (!std::isfinite(cost[x])) fail(s.state_names[x] + ": commanded without a bounded entry (" + name_of(x) + ")");
    on_stack[x] = 1;
    double worst = -1;
    next_of(x, [&](const std::string& event, int e, std::size_t y) {
      if (event == "C" && (y == x || !alarm_possible(region[x]))) return;  // latched; or the leader is not in the way
      double t = self(self, y);
      if (is_region && e == s.command[x]) t += cost[x];                     // the field flies until its crossing is confirmed
      else if (!is_region && region[y].ring > 1) t += tau_d_s + smoothing_s;  // confirmation's tau_d, then the blend
      if (t > worst) worst = t, best_next[x] = y, best_event[x] = e;
    });
    on_stack[x] = 0;
    if (worst < 0) {
      fail("the state " + s.state_names[x] + " has no move outside ring 1");
      worst = kInf;
    }
    return longest[x] = worst;
  };
  for (int x0 : s.initial) {
    const auto x = static_cast<std::size_t>(x0);
    if (region[x].ring <= 1) continue;
    ++out.starts;
    const double t = solve(solve, x);
    out.by_start[des::region_name(region[x])] = t;
    if (out.worst_start.empty() || t > out.bound_s) {
      out.bound_s = t;
      out.worst_start = des::region_name(region[x]);
      std::ostringstream path;
      for (std::size_t y = x, k = 0; y < n && k < 4 * static_cast<std::size_t>(p.rings() + p.sectors()) && region[y].ring != 1; y = best_next[y], ++k)
        if (!label_of[y].empty())  // a region state left by the alarm flies nothing: the turn after it does
          path << (path.tellp() > 0 ? " > " : "") << (best_event[y] == s.command[y] ? name_of(y) : des::region_name(region[y]) + " C");
      out.worst_path = path.str();
    }
  }
  if (out.starts == 0) fail("no initial state outside ring 1");
  if (!out.unbounded.empty()) out.bound_s = kInf;

  // The entries the supervisor commands, and B on each of them.
  for (const auto& [e, a] : memo) {
    ++out.entries;
    if (!std::isfinite(a)) continue;
    out.longest_entry_s = std::max(out.longest_entry_s, a);
    const auto box = widened_box(p, e->cell, e->label, band_m);
    double step = 0;
    const double b = simulated_leave_time(p, *e, *box, a, step);
    out.simulated += 9;
    out.simulated_longest_s = std::max(out.simulated_longest_s, b);
    out.tightest_ratio = std::max(out.tightest_ratio, b / a);
    if (b > a + step && out.simulated_over++ == 0)
      out.first_over = des::region_name(e->cell) + " " + to_string(e->label) + ": a start took " + std::to_string(b) + " s to leave, bound " +
                       std::to_string(a) + " s";
  }
  return out;
}

}  // namespace hfc::formation
