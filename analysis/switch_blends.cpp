#include "analysis/switch_blends.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "synthesis/formation/spherical_controllers.hpp"

namespace hfc::formation {

Eigen::Vector3d slerp_blend(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
  const double ra = a.norm(), rb = b.norm();
  if (ra == 0 || rb == 0) return (1 - s) * a + s * b;
  const Eigen::Vector3d ua = a / ra, ub = b / rb;
  const double omega = std::atan2(ua.cross(ub).norm(), ua.dot(ub));
  const double r = (1 - s) * ra + s * rb;
  if (omega < 1e-12) return r * ub;
  // The unit vector in the arc's plane perpendicular to ua, towards ub; opposite directions have no
  // shortest arc: turn in the plane (a planar value stays planar), else towards x.
  Eigen::Vector3d p = ub - ua.dot(ub) * ua;
  if (p.norm() < 1e-9) p = ua.head<2>().norm() > 1e-9 ? Eigen::Vector3d(-ua.y(), ua.x(), 0) : Eigen::Vector3d::UnitX() - ua.x() * ua;
  return r * (std::cos(s * omega) * ua + std::sin(s * omega) * p.normalized());
}

namespace {

std::string vec(const Eigen::Vector3d& u, int dim) {
  std::ostringstream o;
  o.precision(4);
  o << "(" << u.x() << ", " << u.y();
  if (dim == 3) o << ", " << u.z();
  o << ")";
  return o.str();
}

// The feasible entries by graph index (cell * labels + label), null elsewhere.
template <class Entry, class Label>
std::vector<const Entry*> feasible_entries(const std::vector<Entry>& entries, const std::vector<Label>& label, const std::map<std::string, int>& index) {
  std::vector<const Entry*> out(index.size() * label.size(), nullptr);
  for (const Entry& e : entries) {
    const auto it = index.find(des::region_name(e.cell));
    const auto l = std::find(label.begin(), label.end(), e.label);
    if (e.feasible && it != index.end() && l != label.end())
      out[static_cast<std::size_t>(it->second) * label.size() + static_cast<std::size_t>(l - label.begin())] = &e;
  }
  return out;
}

// The 2-D table seen through graph indices: cells, entries, vertices, and each
// blocked-facet condition with the neighbour across its edge.
struct Polar {
  static constexpr int kVertices = 4, kDim = 2;
  struct Condition {
    Eigen::Vector2d c;
    int neighbour;  ///< graph index, -1 beyond the horizon
    std::string name;
  };
  const VertexTable& t;
  std::vector<CellIndex> cell;
  std::vector<ControlLabel> label;
  std::vector<const CellLabelEntry*> entry;  ///< by cell * labels + label, null where infeasible

  Polar(const VertexTable& table, const des::CellGraph& g, const std::map<std::string, int>& index) : t(table) {
    const PolarPartition& p = t.partition;
    cell.resize(g.names.size());
    for (int i = 1; i <= p.rings(); ++i)
      for (int j = 1; j <= p.sectors(); ++j) {
        const auto it = index.find(des::region_name(CellIndex{i, j}));
        if (it == index.end()) throw std::invalid_argument("switch blends: the cell graph has no " + des::region_name(CellIndex{i, j}));
        cell[static_cast<std::size_t>(it->second)] = {i, j};
      }
    for (const std::string& l : g.labels) {
      const auto parsed = parse_label(l);
      if (!parsed) throw std::invalid_argument("switch blends: the cell graph's label " + l + " is not a 2-D label");
      label.push_back(*parsed);
    }
    entry = feasible_entries(t.entries, label, index);
  }
  int neighbour(int c, Edge e, const std::map<std::string, int>& index) const {
    const CellIndex& x = cell[static_cast<std::size_t>(c)];
    const int dr = e == Edge::RPlus ? 1 : e == Edge::RMinus ? -1 : 0, dt = e == Edge::ThetaPlus ? 1 : e == Edge::ThetaMinus ? -1 : 0;
    const CellIndex n = t.partition.across(x, dr, dt);
    return n.ring == 0 ? -1 : index.at(des::region_name(n));
  }
  Eigen::Vector3d position(int c, int m) const {
    const Eigen::Vector2d v = t.partition.vertex(cell[static_cast<std::size_t>(c)], m);
    return {v.x(), v.y(), 0};
  }
  Eigen::Vector3d value(int field, int m) const {
    const Eigen::Vector2d& u = entry[static_cast<std::size_t>(field)]->u[static_cast<std::size_t>(m)];
    return {u.x(), u.y(), 0};
  }
  std::vector<std::vector<Condition>> blocked(int c, int l, const std::map<std::string, int>& index) const {
    const CellConstraints cc = cell_constraints(t.partition, cell[static_cast<std::size_t>(c)], label[static_cast<std::size_t>(l)]);
    std::vector<std::vector<Condition>> out(kVertices);
    for (int m = 0; m < kVertices; ++m)
      for (const VertexConstraint& k : cc.at[static_cast<std::size_t>(m)])
        if (!k.exit_condition) out[static_cast<std::size_t>(m)].push_back({k.c, neighbour(c, k.edge, index), "edge " + to_string(k.edge)});
    return out;
  }
  double slack(const Condition& k, const Eigen::Vector3d& u) const { return -k.c.dot(u.head<2>()) / t.bound.v_max; }
  std::string name(int c) const { return des::region_name(cell[static_cast<std::size_t>(c)]); }
  std::string label_name(int l) const { return to_string(label[static_cast<std::size_t>(l)]); }
};

struct Spherical {
  static constexpr int kVertices = 8, kDim = 3;
  struct Condition {
    FacetCondition f;
    int neighbour;
    std::string name;
  };
  const VertexTable3& t;
  std::vector<SphericalCellIndex> cell;
  std::vector<Label3> label;
  std::vector<const CellLabelEntry3*> entry;

  Spherical(const VertexTable3& table, const des::CellGraph& g, const std::map<std::string, int>& index) : t(table) {
    const SphericalPartition& p = t.partition;
    cell.resize(g.names.size());
    for (int i = 1; i <= p.rings(); ++i)
      for (int j = 1; j <= p.sectors(); ++j)
        for (int k = 1; k <= p.cones(); ++k) {
          const SphericalCellIndex x{i, j, k};
          const auto it = index.find(des::region_name(x));
          if (it == index.end()) throw std::invalid_argument("switch blends: the cell graph has no " + des::region_name(x));
          cell[static_cast<std::size_t>(it->second)] = x;
        }
    for (const std::string& l : g.labels) {
      const auto it = std::find_if(kAllLabels3.begin(), kAllLabels3.end(), [&](Label3 x) { return to_string(x) == l; });
      if (it == kAllLabels3.end()) throw std::invalid_argument("switch blends: the cell graph's label " + l + " is not a 3-D label");
      label.push_back(*it);
    }
    entry = feasible_entries(t.entries, label, index);
  }
  int neighbour(int c, Facet f, const std::map<std::string, int>& index) const {
    const SphericalPartition& p = t.partition;
    SphericalCellIndex n = cell[static_cast<std::size_t>(c)];
    switch (f) {
      case Facet::RPlus: ++n.ring; break;
      case Facet::RMinus: --n.ring; break;
      case Facet::ThetaPlus: n.sector = n.sector % p.sectors() + 1; break;
      case Facet::ThetaMinus: n.sector = (n.sector + p.sectors() - 2) % p.sectors() + 1; break;
      case Facet::PhiPlus: ++n.cone; break;
      case Facet::PhiMinus: --n.cone; break;
    }
    if (n.ring < 1 || n.ring > p.rings() || n.cone < 1 || n.cone > p.cones()) return -1;
    return index.at(des::region_name(n));
  }
  Eigen::Vector3d position(int c, int m) const { return t.partition.vertex(cell[static_cast<std::size_t>(c)], m); }
  Eigen::Vector3d value(int field, int m) const { return entry[static_cast<std::size_t>(field)]->u[static_cast<std::size_t>(m)]; }
  std::vector<std::vector<Condition>> blocked(int c, int l, const std::map<std::string, int>& index) const {
    const CellConstraints3 cc = cell_constraints(t.partition, cell[static_cast<std::size_t>(c)], label[static_cast<std::size_t>(l)]);
    std::vector<std::vector<Condition>> out(kVertices);
    for (int m = 0; m < kVertices; ++m)
      for (const FacetCondition& k : cc.at[static_cast<std::size_t>(m)])
        if (!k.exit_condition) out[static_cast<std::size_t>(m)].push_back({k, neighbour(c, k.facet, index), "facet " + to_string(k.facet)});
    return out;
  }
  double slack(const Condition& k, const Eigen::Vector3d& u) const { return -facet_max(k.f, u) / t.bound.v_max; }
  std::string name(int c) const { return des::region_name(cell[static_cast<std::size_t>(c)]); }
  std::string label_name(int l) const { return to_string(label[static_cast<std::size_t>(l)]); }
};

template <class Geometry>
SwitchBlendCheck check(const des::DecisionTable& s, const des::CellGraph& g, const Geometry& geo, const std::map<std::string, int>& index,
                       double tau_d_s, double smoothing_s, int samples) {
  constexpr int V = Geometry::kVertices;
  // Switches are at least tau_d apart (a crossing is confirmed tau_d after the estimate entered the cell), so
  // with Delta t <= tau_d every blend is over before the next switch: it starts from the previous entry's values.
  // Otherwise a blend may be interrupted at s >= sigma, and A takes the closure.
  const bool complete = smoothing_s <= tau_d_s;
  const double sigma = std::min(1.0, tau_d_s / smoothing_s);
  const int L = static_cast<int>(g.labels.size());
  const double R = geo.t.partition.horizon_radius();
  SwitchBlendCheck out;
  out.blends_complete = complete;

  // Each state's region (the plant part of its name) and, where it commands, the field it sets.
  std::vector<int> region(static_cast<std::size_t>(s.states), -1), field(static_cast<std::size_t>(s.states), -1);
  for (int x = 0; x < s.states; ++x) {
    const std::string& n = s.state_names[static_cast<std::size_t>(x)];
    const auto it = index.find(n.substr(0, n.find('|')));
    if (it == index.end()) continue;
    region[static_cast<std::size_t>(x)] = it->second;
    const int cmd = s.command[static_cast<std::size_t>(x)];
    if (cmd < 0) continue;
    const auto l = std::find(g.labels.begin(), g.labels.end(), s.event_names[static_cast<std::size_t>(cmd)]);
    if (l != g.labels.end()) field[static_cast<std::size_t>(x)] = it->second * L + static_cast<int>(l - g.labels.begin());
  }
  auto next_of = [&](int x, int e) {
    for (int k = s.offset[static_cast<std::size_t>(x)]; k < s.offset[static_cast<std::size_t>(x) + 1]; ++k)
      if (s.edge_event[static_cast<std::size_t>(k)] == e) return s.edge_next[static_cast<std::size_t>(k)];
    return -1;
  };

  // The fields that may be flying when the stepper enters each state (-1: none yet). A region state's
  // command sets its field; every other step (detections, the alarm before a command) carries the field on.
  std::vector<std::set<int>> flying(static_cast<std::size_t>(s.states));
  std::vector<int> work;
  for (int x : s.initial) flying[static_cast<std::size_t>(x)].insert(-1), work.push_back(x);
  while (!work.empty()) {
    const int x = work.back();
    work.pop_back();
    for (int k = s.offset[static_cast<std::size_t>(x)]; k < s.offset[static_cast<std::size_t>(x) + 1]; ++k) {
      const int e = s.edge_event[static_cast<std::size_t>(k)], y = s.edge_next[static_cast<std::size_t>(k)];
      const bool sets = field[static_cast<std::size_t>(x)] >= 0 && e == s.command[static_cast<std::size_t>(x)];
      bool grew = false;
      if (sets) grew = flying[static_cast<std::size_t>(y)].insert(field[static_cast<std::size_t>(x)]).second;
      else
        for (int f : flying[static_cast<std::size_t>(x)]) grew |= flying[static_cast<std::size_t>(y)].insert(f).second;
      if (grew) work.push_back(y);
    }
  }

  // The vertex of the previous field a new vertex starts from (formation_interface.cpp's set_field):
  // a new label in the same cell, vertex by vertex; another cell, the first vertex at the same point.
  auto source = [&](int from, int to, int m) {
    const int cf = from / L, ct = to / L;
    if (cf == ct) return m;
    const Eigen::Vector3d p = geo.position(ct, m);
    for (int k = 0; k < V; ++k)
      if ((geo.position(cf, k) - p).norm() <= 1e-9 * R) return k;
    return -1;
  };

  // The switches, and each field's predecessors (over every state: A's closure ignores which state).
  struct Switch {
    int from, to, state;
  };
  std::vector<Switch> switches;
  std::map<int, std::set<int>> preceded_by;
  for (int x = 0; x < s.states; ++x) {
    const int to = field[static_cast<std::size_t>(x)];
    if (region[static_cast<std::size_t>(x)] < 0 || s.command[static_cast<std::size_t>(x)] < 0) continue;
    for (int from : flying[static_cast<std::size_t>(x)]) {
      if (from < 0 || from == to) continue;
      if (to < 0 || !geo.entry[static_cast<std::size_t>(to)]) {
        if (out.missing++ == 0)
          out.first_missing = geo.name(region[static_cast<std::size_t>(x)]) + " " + s.event_names[static_cast<std::size_t>(s.command[static_cast<std::size_t>(x)])] +
                                ": commanded without a feasible entry";
        continue;
      }
      if (!geo.entry[static_cast<std::size_t>(from)]) continue;  // reported where it is commanded
      switches.push_back({from, to, x});
      preceded_by[to].insert(from);
    }
  }
  out.switches = static_cast<int>(switches.size());

  // A: the values a vertex can show at a switch lie in the cone of the values, at that point, of the
  // fields that can precede there (the backward closure of the switches that share it).
  struct Source {
    Eigen::Vector3d u;
    int field, vertex;
  };
  std::map<std::pair<int, int>, std::vector<Source>> cone_memo;
  auto cone_values = [&](int f, int k) -> const std::vector<Source>& {
    auto [it, fresh] = cone_memo.try_emplace({f, k});
    if (!fresh) return it->second;
    std::set<std::pair<int, int>> seen{{f, k}};
    std::vector<std::pair<int, int>> stack{{f, k}};
    while (!stack.empty()) {
      const auto [h, j] = stack.back();
      stack.pop_back();
      it->second.push_back({geo.value(h, j), h, j});
      const auto p = preceded_by.find(h);
      if (p == preceded_by.end()) continue;
      for (int before : p->second)
        if (const int i = source(before, h, j); i >= 0 && seen.insert({before, i}).second) stack.emplace_back(before, i);
    }
    return it->second;
  };

  std::map<std::pair<int, int>, std::vector<std::vector<typename Geometry::Condition>>> blocked_memo;
  for (const Switch& w : switches) {
    // The crossings the supervisor expects after this command: the regions one step from the state it leads to.
    std::set<int> expected;
    const int after = next_of(w.state, s.command[static_cast<std::size_t>(w.state)]);
    if (after >= 0)
      for (int k = s.offset[static_cast<std::size_t>(after)]; k < s.offset[static_cast<std::size_t>(after) + 1]; ++k)
        if (const int r = region[static_cast<std::size_t>(s.edge_next[static_cast<std::size_t>(k)])]; r >= 0) expected.insert(r);
    auto [bit, fresh] = blocked_memo.try_emplace({w.to / L, w.to % L});
    if (fresh) bit->second = geo.blocked(w.to / L, w.to % L, index);
    for (int m = 0; m < V; ++m) {
      const int k = source(w.from, w.to, m);
      if (k < 0) continue;
      ++out.shared_starts;
      std::vector<const typename Geometry::Condition*> required;
      for (const auto& c : bit->second[static_cast<std::size_t>(m)])
        if (c.neighbour < 0 || !expected.count(c.neighbour)) required.push_back(&c);
      auto describe = [&](const typename Geometry::Condition& c, const Eigen::Vector3d& u, double sl) {
        return geo.name(w.from / L) + " " + geo.label_name(w.from % L) + " -> " + geo.name(w.to / L) + " " + geo.label_name(w.to % L) + ", vertex v" +
               std::to_string(m) + ": " + c.name + " blocked, start value " + vec(u, Geometry::kDim) + " has slack " + std::to_string(sl);
      };
      // A: the values this start can take; one outside a required condition is a start the flight module cuts.
      const std::vector<Source> direct{{geo.value(w.from, k), w.from, k}};
      bool cut = false;
      for (const Source& v : complete ? direct : cone_values(w.from, k))
        for (const auto* c : required) {
          const double sl = geo.slack(*c, v.u);
          ++out.judged;
          if (sl > 0) {
            out.smallest_slack = std::min(out.smallest_slack, sl);
          } else if (!cut) {
            cut = true;
            if (out.starts_cut == 0)
              out.first_cut = describe(*c, v.u, sl) + " (" + geo.name(v.field / L) + " " + geo.label_name(v.field % L) + "'s value at its v" +
                              std::to_string(v.vertex) + ")";
          }
        }
      out.starts_cut += cut;
      // The blend's rate where it is kept and exact (Delta t <= tau_d): |du/ds| = sqrt(dr^2 + r(s)^2 angle^2)
      // with r linear in s, so at most sqrt(dr^2 + max(r)^2 angle^2), over Delta t.
      const Eigen::Vector3d start = geo.value(w.from, k), target = geo.value(w.to, m);
      if (complete && !cut) {
        const double angle = std::atan2(start.cross(target).norm(), start.dot(target)), dr = target.norm() - start.norm();
        const double r = std::max(start.norm(), target.norm());
        out.largest_blend_rate_m_s2 = std::max(out.largest_blend_rate_m_s2, std::sqrt(dr * dr + r * r * angle * angle) / smoothing_s);
      }
      // B: the blends the flight module keeps (their start inside every required condition), sampled along
      // the arc; the previous blend completed or, with Delta t > tau_d, interrupted at s1 >= tau_d / Delta t.
      std::vector<Eigen::Vector3d> starts{start};
      if (const auto p = preceded_by.find(w.from); !complete && p != preceded_by.end())
        for (int before : p->second)
          if (const int i = source(before, w.from, k); i >= 0)
            for (int a = 0; a < samples; ++a) starts.push_back(slerp_blend(geo.value(before, i), geo.value(w.from, k), sigma + (1 - sigma) * double(a) / samples));
      for (const Eigen::Vector3d& a : starts) {
        if (std::any_of(required.begin(), required.end(), [&](const auto* c) { return !(geo.slack(*c, a) > 0); })) continue;  // cut
        Eigen::Vector3d before = a;
        for (int b = 0; b <= samples; ++b) {
          const Eigen::Vector3d u = slerp_blend(a, target, double(b) / samples);
          if (b > 0) out.sampled_blend_rate_m_s2 = std::max(out.sampled_blend_rate_m_s2, (u - before).norm() * samples / smoothing_s);
          before = u;
          for (const auto* c : required) {
            ++out.sampled;
            if (const double sl = geo.slack(*c, u); sl <= 0 && out.sampled_violations++ == 0) out.first_sampled_violation = describe(*c, u, sl);
          }
        }
      }
    }
  }
  return out;
}

std::map<std::string, int> checked_index(const des::CellGraph& cells, int partition_cells, double tau_d_s, double smoothing_s, int samples) {
  if (!(tau_d_s > 0) || !std::isfinite(tau_d_s)) throw std::invalid_argument("switch blends: tau_d_s must be positive, got " + std::to_string(tau_d_s));
  if (!(smoothing_s > 0) || !std::isfinite(smoothing_s))
    throw std::invalid_argument("switch blends: smoothing_s (Delta t) must be positive, got " + std::to_string(smoothing_s));
  if (samples < 1) throw std::invalid_argument("switch blends: samples_per_blend must be at least 1, got " + std::to_string(samples));
  if (static_cast<int>(cells.names.size()) != partition_cells)
    throw std::invalid_argument("switch blends: the cell graph has " + std::to_string(cells.names.size()) + " cells, the vertex table's partition " +
                                std::to_string(partition_cells));
  std::map<std::string, int> index;
  for (std::size_t c = 0; c < cells.names.size(); ++c) index[cells.names[c]] = static_cast<int>(c);
  return index;
}

}  // namespace

SwitchBlendCheck check_switch_blends(const des::DecisionTable& supervisor, const des::CellGraph& cells, const VertexTable& table, double tau_d_s,
                                     double smoothing_s, int samples) {
  const std::map<std::string, int> index = checked_index(cells, table.partition.cell_count(), tau_d_s, smoothing_s, samples);
  return check(supervisor, cells, Polar(table, cells, index), index, tau_d_s, smoothing_s, samples);
}

SwitchBlendCheck check_switch_blends(const des::DecisionTable& supervisor, const des::CellGraph& cells, const VertexTable3& table, double tau_d_s,
                                     double smoothing_s, int samples) {
  const std::map<std::string, int> index = checked_index(cells, table.partition.cell_count(), tau_d_s, smoothing_s, samples);
  return check(supervisor, cells, Spherical(table, cells, index), index, tau_d_s, smoothing_s, samples);
}

}  // namespace hfc::formation
