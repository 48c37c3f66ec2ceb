#include "analysis/reach_time.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace hfc::formation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A: over `directions` unit vectors d = direction(k), the least extent(k, d) / min_m d'u_m with progress
// (min > 0) along d; infinite where no direction shows any.
template <class Values, class Direction, class Extent>
double best_direction_time(const Values& u, int directions, Direction&& direction, Extent&& extent) {
  double best = kInf;
  for (int k = 0; k < directions; ++k) {
    const auto d = direction(k);
    double m = kInf;
    for (const auto& v : u) m = std::min(m, d.dot(v));
    if (m > 0) best = std::min(best, extent(k, d) / m);
  }
  return best;
}

// B: the field f integrated (RK4, step_s) from x until `in_box(x)` fails or 2 limit_s pass; the time taken.
template <class Vec, class Field, class InBox>
double integrated_leave_time(Vec x, Field&& f, InBox&& in_box, double step_s, double limit_s) {
  double t = 0;
  while (in_box(x) && t <= 2 * limit_s) {
    const Vec k1 = f(x), k2 = f(x + 0.5 * step_s * k1), k3 = f(x + 0.5 * step_s * k2), k4 = f(x + step_s * k3);
    x += step_s / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    t += step_s;
  }
  return t;
}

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
  auto angle = [&](int k) { return 2 * M_PI * k / directions; };
  return best_direction_time(
      e.u, directions, [&](int k) { return Eigen::Vector2d(std::cos(angle(k)), std::sin(angle(k))); },
      [&](int k, const Eigen::Vector2d&) { return extent(p, e.cell, box, angle(k)); });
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
      const Eigen::Vector2d x(rho * std::cos(a), rho * std::sin(a));
      const auto in_box = [&](const Eigen::Vector2d& y) { return inside(box, p.local_coordinates(e.cell, y)); };
      longest = std::max(longest, integrated_leave_time(x, f, in_box, step_s, limit_s));
    }
  return longest;
}

// 3-D (Theorems 6-7): the box in (lambda_r, lambda_theta, lambda_phi), widened past the exit facet as far as
// SphericalPartition::distance_to_cell takes to reach b: past a theta facet the wedge distance is
// r sin(phi) sin(excess) >= r_i min(sin phi_k, sin phi_k+1) sin(excess); past a cone r sin(excess) >= r_i
// sin(excess). nullopt where the band cannot be reached: a theta facet of a cell touching the polar axis
// (r sin(phi) vanishes there: the detector cannot tell sectors apart within b of the axis), a band wider than
// the inner radius, or a cone widened past the axis.
struct LambdaBox3 {
  double r0 = 0, r1 = 1, t0 = 0, t1 = 1, p0 = 0, p1 = 1;
};

std::optional<LambdaBox3> widened_box(const SphericalPartition& p, const SphericalCellIndex& c, Label3 l, double b) {
  LambdaBox3 box;
  const std::optional<Facet> exit = exit_facet(l);
  if (!exit || b == 0) return box;
  const double w = p.r(2) - p.r(1), inner = p.r(c.ring), sector = p.theta(2) - p.theta(1), cone = p.phi(2) - p.phi(1);
  switch (*exit) {
    case Facet::RMinus: box.r0 = -std::min(b, inner) / w; break;
    case Facet::RPlus: box.r1 = 1 + b / w; break;
    case Facet::ThetaPlus:
    case Facet::ThetaMinus: {
      const double reach = inner * std::min(std::sin(p.phi(c.cone)), std::sin(p.phi(c.cone + 1)));
      if (!(b < reach)) return std::nullopt;
      const double t = std::asin(b / reach) / sector;
      if (*exit == Facet::ThetaPlus) box.t1 = 1 + t;
      else box.t0 = -t;
      break;
    }
    case Facet::PhiPlus:
    case Facet::PhiMinus: {
      if (!(b < inner)) return std::nullopt;
      const double e = std::asin(b / inner);
      if (*exit == Facet::PhiPlus) {
        if (p.phi(c.cone + 1) + e > M_PI) return std::nullopt;
        box.p1 = 1 + e / cone;
      } else {
        if (p.phi(c.cone) - e < 0) return std::nullopt;
        box.p0 = -e / cone;
      }
      break;
    }
  }
  return box;
}

// The extent along d of the spherical block a box covers. d'x = r g(theta, phi), g = d'n with n the unit
// vector of (theta, phi) (NED, SphericalPartition::cartesian): linear in r, and g has its extremes over the
// (theta, phi) rectangle at its corners, on its edges where the derivative along the edge vanishes, or
// inside where n = +-d.
double extent(const SphericalPartition& p, const SphericalCellIndex& c, const LambdaBox3& box, const Eigen::Vector3d& d) {
  const double w = p.r(2) - p.r(1), sector = p.theta(2) - p.theta(1), cone = p.phi(2) - p.phi(1);
  const double rho0 = std::max(0.0, p.r(c.ring) + box.r0 * w), rho1 = p.r(c.ring) + box.r1 * w;
  const double a0 = p.theta(c.sector) + box.t0 * sector, a1 = p.theta(c.sector) + box.t1 * sector;
  const double f0 = std::max(0.0, p.phi(c.cone) + box.p0 * cone), f1 = std::min(M_PI, p.phi(c.cone) + box.p1 * cone);
  double g_lo = kInf, g_hi = -kInf;
  auto take = [&](double th, double ph) {
    const double g = d.dot(SphericalPartition::cartesian(1, th, ph));
    g_lo = std::min(g_lo, g), g_hi = std::max(g_hi, g);
  };
  auto in_theta = [&](double th, auto&& visit) {  // th + 2 pi k, the first at or after a0, if within a1
    const double k = std::ceil((a0 - th) / (2 * M_PI));
    if (const double in = th + 2 * M_PI * k; in <= a1) visit(in);
  };
  auto in_phi = [&](double ph, auto&& visit) {
    for (double q : {ph - 2 * M_PI, ph - M_PI, ph, ph + M_PI})
      if (q >= f0 && q <= f1) visit(q);
  };
  const double delta = std::atan2(d.y(), d.x());
  for (double th : {a0, a1}) {
    for (double ph : {f0, f1}) take(th, ph);
    // g = A sin(phi) + B cos(phi) along theta = th: stationary where tan(phi) = A / B.
    const double A = d.x() * std::cos(th) + d.y() * std::sin(th), B = -d.z();
    in_phi(std::atan2(A, B), [&](double ph) { take(th, ph); });
  }
  for (double ph : {f0, f1})  // g = sin(phi) (dx cos + dy sin)(theta) + const: stationary at delta, delta + pi
    for (double th : {delta, delta + M_PI}) in_theta(th, [&](double t) { take(t, ph); });
  // n = d: cos(phi) = -dz, theta = delta; n = -d: the antipode.
  for (const double sgn : {1.0, -1.0}) {
    const double ph = std::acos(std::clamp(-sgn * d.z(), -1.0, 1.0));
    const double th = sgn > 0 ? delta : delta + M_PI;
    if (ph >= f0 && ph <= f1) in_theta(th, [&](double t) { take(t, ph); });
  }
  const double hi = std::max(rho0 * g_hi, rho1 * g_hi), lo = std::min(rho0 * g_lo, rho1 * g_lo);
  return hi - lo;
}

// As the 2-D leave_time, over directions spread evenly on the sphere (a Fibonacci lattice).
double leave_time(const SphericalPartition& p, const CellLabelEntry3& e, const LambdaBox3& box, int directions) {
  const double golden = M_PI * (3 - std::sqrt(5.0));
  return best_direction_time(
      e.u, directions,
      [&](int k) {
        const double z = 1 - 2 * (k + 0.5) / directions, r = std::sqrt(1 - z * z);
        return Eigen::Vector3d(r * std::cos(golden * k), r * std::sin(golden * k), z);
      },
      [&](int, const Eigen::Vector3d& d) { return extent(p, e.cell, box, d); });
}

bool inside(const LambdaBox3& b, const Eigen::Vector3d& l) {
  return l.x() >= b.r0 && l.x() <= b.r1 && l.y() >= b.t0 && l.y() <= b.t1 && l.z() >= b.p0 && l.z() <= b.p1;
}

// B in 3-D: the flown field from a 2 x 2 x 2 grid of starts, RK4 of limit / 200 (the 2-D step of 10 ms over
// a 3-D set's thousands of entries took minutes).
double simulated_leave_time(const SphericalPartition& p, const CellLabelEntry3& e, const LambdaBox3& box, double limit_s, double& step_s) {
  auto f = [&](const Eigen::Vector3d& x) { return interpolate_flown(p, e.cell, e.u, x); };
  step_s = limit_s / 200;
  const double w = p.r(2) - p.r(1), sector = p.theta(2) - p.theta(1), cone = p.phi(2) - p.phi(1);
  double longest = 0;
  for (double lr : {0.1, 0.9})
    for (double lt : {0.1, 0.9})
      for (double lp : {0.1, 0.9}) {
        const Eigen::Vector3d x =
            SphericalPartition::cartesian(p.r(e.cell.ring) + lr * w, p.theta(e.cell.sector) + lt * sector, p.phi(e.cell.cone) + lp * cone);
        const auto in_box = [&](const Eigen::Vector3d& y) { return inside(box, p.local_coordinates(e.cell, y)); };
        longest = std::max(longest, integrated_leave_time(x, f, in_box, step_s, limit_s));
      }
  return longest;
}

void check_band(double band_m) {
  if (!(band_m >= 0) || !std::isfinite(band_m)) throw std::invalid_argument("reach time: band_m must be finite and >= 0, got " + std::to_string(band_m));
}

}  // namespace

namespace {

// Either partition: A in the cell and over the cell widened by the band past its exit (Box: the partition's
// lambda box); `exits`: the entry's label leaves through a facet.
template <class Box, class Partition, class Entry>
EntryExitTime exit_times(const Partition& p, const Entry& e, double band_m, int directions, int least_directions, bool exits) {
  check_band(band_m);
  if (directions < least_directions)
    throw std::invalid_argument("reach time: directions must be at least " + std::to_string(least_directions) + ", got " + std::to_string(directions));
  EntryExitTime out;
  if (!e.feasible || !exits) return out;
  out.in_cell_s = leave_time(p, e, Box{}, directions);
  if (const auto box = widened_box(p, e.cell, e.label, band_m)) out.confirmed_s = leave_time(p, e, *box, directions);
  return out;
}

}  // namespace

EntryExitTime entry_exit_time(const PolarPartition& p, const CellLabelEntry& e, double band_m, int directions) {
  return exit_times<LambdaBox>(p, e, band_m, directions, 4, exit_edge(e.label).has_value());
}

EntryExitTime entry_exit_time(const SphericalPartition& p, const CellLabelEntry3& e, double band_m, int directions) {
  return exit_times<LambdaBox3>(p, e, band_m, directions, 8, exit_facet(e.label).has_value());
}

namespace {

void check_interface(double tau_d_s, double smoothing_s, double band_m) {
  for (const auto& [name, v] : {std::pair<const char*, double>{"tau_d_s", tau_d_s}, {"smoothing_s (Delta t)", smoothing_s}})
    if (!(v >= 0) || !std::isfinite(v)) throw std::invalid_argument(std::string("reach time: ") + name + " must be finite and >= 0, got " + std::to_string(v));
  check_band(band_m);
}

// The region names of the partition, each with its index in the cell graph; refuses a graph of another partition.
template <class Cell>
std::map<std::string, int> graph_index(const des::CellGraph& g, const std::vector<Cell>& cells) {
  if (g.names.size() != cells.size())
    throw std::invalid_argument("reach time: the cell graph has " + std::to_string(g.names.size()) + " cells, the vertex table's partition " +
                                std::to_string(cells.size()));
  std::map<std::string, int> index;
  for (std::size_t k = 0; k < g.names.size(); ++k) index[g.names[k]] = static_cast<int>(k);
  for (const Cell& c : cells)
    if (!index.count(des::region_name(c))) throw std::invalid_argument("reach time: the partition's region " + des::region_name(c) + " is not in the cell graph");
  return index;
}

// The path search over the supervisor's decision table, for either partition (regions are the cell graph's):
// entry_time(region, label) is the commanded entry's widened-cell time (infinite without a bounded entry),
// alarm_possible(region) whether the flight module may raise C on entering it.
template <class EntryTime, class AlarmPossible>
ReachTimeBound bound_paths(const des::DecisionTable& s, const des::CellGraph& g, const std::map<std::string, int>& index, double tau_d_s,
                           double smoothing_s, EntryTime&& entry_time, AlarmPossible&& alarm_possible) {
  ReachTimeBound out;
  const auto n = static_cast<std::size_t>(s.states);
  // Per state: its region (-1: a detection element) and, where it commands, the entry's widened-cell time.
  std::vector<int> region(n, -1);
  std::vector<double> cost(n, 0);
  std::vector<std::string> label_of(n);
  auto ring = [&](std::size_t x) { return region[x] < 0 ? 0 : g.ring[static_cast<std::size_t>(region[x])]; };
  auto region_of = [&](std::size_t x) { return g.names[static_cast<std::size_t>(region[x])]; };
  for (std::size_t x = 0; x < n; ++x) {
    const std::string& name = s.state_names[x];
    const auto it = index.find(name.substr(0, name.find('|')));
    if (it == index.end()) continue;
    region[x] = it->second;
    if (ring(x) == 1) continue;
    const int cmd = s.command[x];
    if (cmd < 0) continue;
    label_of[x] = s.event_names[static_cast<std::size_t>(cmd)];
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
  auto name_of = [&](std::size_t x) { return region_of(x) + (label_of[x].empty() ? "" : " " + label_of[x]); };
  auto fail = [&](const std::string& why) {
    if (out.unbounded.empty()) out.unbounded = why;
  };
  auto solve = [&](auto&& self, std::size_t x) -> double {
    if (longest[x] >= 0) return longest[x];
    const bool is_region = region[x] >= 0;
    if (is_region && ring(x) == 1) return longest[x] = 0;
    if (on_stack[x]) {
      fail("the supervisor can loop outside ring 1 through " + s.state_names[x]);
      return kInf;
    }
    if (is_region && s.command[x] < 0) {
      bool alarm_only = true;  // a region state whose only move is the alarm (taken on entry) is passed through
      next_of(x, [&](const std::string& event, int, std::size_t y) { alarm_only &= event == "C" && region[y] >= 0; });
      if (!alarm_only || s.offset[x] == s.offset[x + 1]) fail("the region state " + s.state_names[x] + " commands nothing outside ring 1");
    }
    // Only the entries of states a run can reach are judged (a turn the alarm never asks for may have none).
    if (!label_of[x].empty()) cost[x] = entry_time(region[x], label_of[x]);
    if (!std::isfinite(cost[x])) fail(s.state_names[x] + ": commanded without a bounded entry (" + name_of(x) + ")");
    on_stack[x] = 1;
    double worst = -1;
    next_of(x, [&](const std::string& event, int e, std::size_t y) {
      if (event == "C" && (y == x || !alarm_possible(region[x]))) return;  // latched; or the leader is not in the way
      double t = self(self, y);
      if (is_region && e == s.command[x]) t += cost[x];                // the field flies until its crossing is confirmed
      else if (!is_region && ring(y) > 1) t += tau_d_s + smoothing_s;  // confirmation's tau_d, then the blend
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
    if (region[x] < 0 || ring(x) <= 1) continue;
    ++out.starts;
    const double t = solve(solve, x);
    out.by_start[region_of(x)] = t;
    if (out.worst_start.empty() || t > out.bound_s) {
      out.bound_s = t;
      out.worst_start = region_of(x);
      std::ostringstream path;
      for (std::size_t y = x, k = 0; y < n && k < n && !(region[y] >= 0 && ring(y) == 1); y = best_next[y], ++k)
        if (!label_of[y].empty())  // a region state left by the alarm flies nothing: the turn after it does
          path << (path.tellp() > 0 ? " > " : "") << (best_event[y] == s.command[y] ? name_of(y) : region_of(y) + " C");
      out.worst_path = path.str();
    }
  }
  if (out.starts == 0) fail("no initial state outside ring 1");
  if (!out.unbounded.empty()) out.bound_s = kInf;
  return out;
}

// B's figures for one entry: `b` the longest integrated time, `a` its bound.
void record_integration(ReachTimeBound& out, const std::string& entry, double a, double b, double step_s, int starts) {
  out.simulated += starts;
  out.simulated_longest_s = std::max(out.simulated_longest_s, b);
  out.tightest_ratio = std::max(out.tightest_ratio, b / a);
  if (b > a + step_s && out.simulated_over++ == 0)
    out.first_over = entry + ": a start took " + std::to_string(b) + " s to leave, bound " + std::to_string(a) + " s";
}

}  // namespace

namespace {

// Either partition: the entries commanded on the paths bound_paths judges (parse: a command's name to its
// label, alarm_possible: on entering a cell), then B on each bounded one (`starts` integrated per entry).
template <class Partition, class Entry, class Cell, class ParseLabel, class AlarmPossible>
ReachTimeBound judge_paths(const des::DecisionTable& s, const des::CellGraph& g, const Partition& p, const std::vector<Entry>& entries,
                           const std::vector<Cell>& cells, ParseLabel&& parse, AlarmPossible&& alarm_possible, double tau_d_s, double smoothing_s,
                           double band_m, int directions, int starts) {
  const std::map<std::string, int> index = graph_index(g, cells);
  std::vector<Cell> cell_at(g.names.size());
  for (const Cell& c : cells) cell_at[static_cast<std::size_t>(index.at(des::region_name(c)))] = c;
  using Label = decltype(Entry::label);
  std::map<std::pair<int, Label>, const Entry*> entry;
  for (const Entry& e : entries)
    if (e.feasible) entry[{index.at(des::region_name(e.cell)), e.label}] = &e;
  std::map<const Entry*, double> memo;
  ReachTimeBound out = bound_paths(
      s, g, index, tau_d_s, smoothing_s,
      [&](int region, const std::string& name) {
        const std::optional<Label> l = parse(name);
        const auto e = l ? entry.find({region, *l}) : entry.end();
        if (e == entry.end()) return kInf;
        auto [m, fresh] = memo.try_emplace(e->second, 0.0);
        if (fresh) m->second = entry_exit_time(p, *e->second, band_m, directions).confirmed_s;
        return m->second;
      },
      [&](int region) { return alarm_possible(cell_at[static_cast<std::size_t>(region)]); });
  for (const auto& [e, a] : memo) {
    ++out.entries;
    if (!std::isfinite(a)) continue;
    out.longest_entry_s = std::max(out.longest_entry_s, a);
    double step = 0;
    const double b = simulated_leave_time(p, *e, *widened_box(p, e->cell, e->label, band_m), a, step);
    record_integration(out, des::region_name(e->cell) + " " + to_string(e->label), a, b, step, starts);
  }
  return out;
}

}  // namespace

ReachTimeBound reach_time_bound(const des::DecisionTable& s, const des::CellGraph& g, const VertexTable& table, double tau_d_s, double smoothing_s,
                                double band_m, const Eigen::Vector2d& leader_m, int directions) {
  check_interface(tau_d_s, smoothing_s, band_m);
  const PolarPartition& p = table.partition;
  std::vector<CellIndex> cells;
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) cells.push_back({i, j});
  if (!leader_m.allFinite()) throw std::invalid_argument("reach time: the leader's position is not finite");
  // The leader sits at a fixed point of the partition frame (the frame is centred on the desired position,
  // which moves with it); the flight module raises the alarm only in its sector, outside its ring, and
  // never when it is beyond the horizon (its ring is then clamped to the outermost).
  const bool leader_inside = leader_m.norm() < p.horizon_radius() * (1 - 1e-9);
  const CellIndex leader = leader_inside ? p.cell_of(leader_m) : CellIndex{p.rings(), 0};
  return judge_paths(
      s, g, p, table.entries, cells, [](const std::string& name) { return parse_label(name); },
      [&](const CellIndex& c) { return leader_inside && c.sector == leader.sector && leader.ring < c.ring; }, tau_d_s, smoothing_s, band_m,
      directions, 9);
}

ReachTimeBound reach_time_bound(const des::DecisionTable& s, const des::CellGraph& g, const VertexTable3& table, double tau_d_s, double smoothing_s,
                                double band_m, const Eigen::Vector3d& leader_m, int directions) {
  check_interface(tau_d_s, smoothing_s, band_m);
  const SphericalPartition& p = table.partition;
  std::vector<SphericalCellIndex> cells;
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j)
      for (int k = 1; k <= p.cones(); ++k) cells.push_back({i, j, k});
  std::map<std::string, Label3> label_named;
  for (Label3 l : kAllLabels3) label_named[to_string(l)] = l;
  if (!leader_m.allFinite()) throw std::invalid_argument("reach time: the leader's position is not finite");
  // As in 2-D: the alarm in the leader's sector and cone, outside its ring, never from beyond the horizon.
  const bool leader_inside = leader_m.norm() < p.horizon_radius() * (1 - 1e-9);
  const SphericalCellIndex leader = leader_inside ? p.cell_of(leader_m) : SphericalCellIndex{p.rings(), 0, 0};
  return judge_paths(
      s, g, p, table.entries, cells,
      [&](const std::string& name) {
        const auto l = label_named.find(name);
        return l == label_named.end() ? std::optional<Label3>{} : std::optional<Label3>{l->second};
      },
      [&](const SphericalCellIndex& c) { return leader_inside && c.sector == leader.sector && c.cone == leader.cone && leader.ring < c.ring; },
      tau_d_s, smoothing_s, band_m, directions, 8);
}

}  // namespace hfc::formation
