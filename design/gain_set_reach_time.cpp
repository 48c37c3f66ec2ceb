#include "design/gain_set_reach_time.hpp"

#include <cstdio>
#include <map>

#include "synthesis/state_space.hpp"
#include "synthesis/des/formation_supervisors.hpp"

namespace hfc {
namespace {

des::DecisionTable decision_table_of(const flight::SupervisorTable& s) {
  des::DecisionTable t;
  t.states = s.states();
  t.events = s.events();
  t.offset = s.offset;
  t.edge_event = s.edge_event;
  t.edge_next = s.edge_next;
  t.command = s.command;
  t.state_names = s.state_names;
  t.event_names = s.event_names;
  for (std::size_t e = 0; e < s.event_kind.size(); ++e) t.controllable.push_back(s.event_kind[e] == flight::SupervisorTable::EventKind::Command);
  std::vector<bool> seen(s.state_names.size(), false);
  for (int x : s.initial_by_cell)
    if (x >= 0 && !seen[static_cast<std::size_t>(x)]) seen[static_cast<std::size_t>(x)] = true, t.initial.push_back(x);
  return t;
}

// The set's values of one entry, vertex by vertex (FormationGains::values: [entry][vertex][dim]).
template <int Dim>
Eigen::Matrix<double, Dim, 1> vertex_value(const flight::FormationGains& f, int entry, int m) {
  Eigen::Matrix<double, Dim, 1> u;
  for (int k = 0; k < Dim; ++k) u(k) = f.values[static_cast<std::size_t>((entry * f.vertices + m) * f.dim + k)];
  return u;
}

}  // namespace

formation::ReachTimeBound reach_time_bound_of(const flight::FormationGains& f, const Eigen::Vector3d& offset_m) {
  const auto convention = formation::parse_count_convention(f.convention);
  const des::DecisionTable table = decision_table_of(f.supervisor);
  const auto labels = static_cast<int>(f.labels.size());
  auto entry_at = [&](int cell, int label) { return f.entry_of[static_cast<std::size_t>(cell * labels + label)]; };
  if (!f.spherical) {
    const formation::PolarPartition p(f.R_m, f.n_r, f.n_theta, convention);
    formation::VertexTable vt{p, formation::VelocityBound{}, {}};
    for (int cell = 0; cell < f.cells; ++cell)
      for (int l = 0; l < labels; ++l) {
        if (entry_at(cell, l) < 0) continue;
        const auto label = formation::parse_label(f.labels[static_cast<std::size_t>(l)]);
        if (!label) throw DesignError("formation/labels: \"" + f.labels[static_cast<std::size_t>(l)] + "\" is not a 2-D label");
        formation::CellLabelEntry e;
        e.cell = {cell / p.sectors() + 1, cell % p.sectors() + 1}, e.label = *label, e.feasible = true;
        for (int m = 0; m < 4; ++m) e.u[static_cast<std::size_t>(m)] = vertex_value<2>(f, entry_at(cell, l), m);
        vt.entries.push_back(e);
      }
    return formation::reach_time_bound(table, des::cell_graph(p), vt, f.tau_d_s, f.smoothing_s, f.detection_band_m, -offset_m.head<2>());
  }
  const formation::SphericalPartition p(f.R_m, f.n_r, f.n_theta, f.n_phi, convention);
  std::map<std::string, formation::Label3> label_named;
  for (formation::Label3 l : formation::kAllLabels3) label_named[formation::to_string(l)] = l;
  formation::VertexTable3 vt{p, formation::VelocityBound{}, {}};
  const int S = p.sectors(), K = p.cones();
  for (int cell = 0; cell < f.cells; ++cell)
    for (int l = 0; l < labels; ++l) {
      if (entry_at(cell, l) < 0) continue;
      const auto label = label_named.find(f.labels[static_cast<std::size_t>(l)]);
      if (label == label_named.end()) throw DesignError("formation/labels: \"" + f.labels[static_cast<std::size_t>(l)] + "\" is not a 3-D label");
      formation::CellLabelEntry3 e;
      e.cell = {cell / (S * K) + 1, (cell / K) % S + 1, cell % K + 1}, e.label = label->second, e.feasible = true;
      for (int m = 0; m < 8; ++m) e.u[static_cast<std::size_t>(m)] = vertex_value<3>(f, entry_at(cell, l), m);
      vt.entries.push_back(e);
    }
  // The partition frame is NED: the leader at minus the offset, its height flipped.
  return formation::reach_time_bound(table, des::cell_graph(p), vt, f.tau_d_s, f.smoothing_s, f.detection_band_m,
                                     Eigen::Vector3d(-offset_m.x(), -offset_m.y(), offset_m.z()));
}

ReachTimeRecheck recheck_reach_time(const flight::GainSet& g) {
  ReachTimeRecheck out;
  for (const flight::VehicleGains& v : g.vehicles) {
    if (!v.formation) continue;
    const formation::ReachTimeBound r = reach_time_bound_of(*v.formation, v.formation->desired_offset_m);
    if (!r.certified()) {
      out.why_not = v.id + ": " + (r.unbounded.empty() ? r.first_over : r.unbounded);
      out.bound_s = std::numeric_limits<double>::infinity();
      out.judged = true;
      out.certified = false;
      break;
    }
    if (!out.judged || r.bound_s > out.bound_s) out.bound_s = r.bound_s, out.worst_start = r.worst_start;
    out.judged = out.certified = true;
  }
  for (const flight::ValidationItem& c : g.validation) {
    if (c.check != "formation: time to ring 1 bounded (abstraction)") continue;
    out.sealed = true;
    out.sealed_figure = c.figure;
    if (!c.passed) break;  // an exported set has none; nothing sealed to agree with
    char within[96];
    std::snprintf(within, sizeof within, "within %.4g s from every start (worst from %s", out.bound_s, out.worst_start.c_str());
    out.agrees = out.certified && c.figure.find(within) != std::string::npos;
  }
  return out;
}

}  // namespace hfc
