#include "flight/formation_interface.hpp"

#include <algorithm>
#include <cmath>

namespace hfc::flight {

using formation::CellIndex;
using formation::SphericalCellIndex;

FormationInterface::FormationInterface(const FormationGains& g, const FormationOptions& o)
    : g_(g), o_(o), offset_(g.desired_offset_m),
      stepper_(g.supervisor.offset, g.supervisor.edge_event, g.supervisor.edge_next, g.supervisor.command,
               g.supervisor.events(), 0) {
  old_.fill(Vertex::Zero());
  new_.fill(Vertex::Zero());
  const auto conv = formation::parse_count_convention(g.convention);
  if (g.spherical) sphere_.emplace(g.R_m, g.n_r, g.n_theta, g.n_phi, conv);
  else polar_.emplace(g.R_m, g.n_r, g.n_theta, conv);
  // Per cell, its outgoing detection events, for a lookup that allocates nothing in the tick.
  const SupervisorTable& s = g.supervisor;
  std::vector<std::vector<std::pair<int, int>>> by_cell(static_cast<std::size_t>(g.cells));
  keep_entry_event_.assign(static_cast<std::size_t>(g.cells), -1);
  for (int e = 0; e < s.events(); ++e) {
    if (s.event_kind[e] == SupervisorTable::EventKind::Detection && s.detection_from[e] < 0)
      keep_entry_event_[static_cast<std::size_t>(s.detection_to[e])] = e;
    else if (s.event_kind[e] == SupervisorTable::EventKind::Detection)
      by_cell[static_cast<std::size_t>(s.detection_from[e])].emplace_back(s.detection_to[e], e);
    if (s.event_kind[e] == SupervisorTable::EventKind::Alarm) alarm_event_ = e;
  }
  detection_offset_.push_back(0);
  for (const auto& v : by_cell) {
    for (const auto& [to, e] : v) detection_to_.push_back(to), detection_event_.push_back(e);
    detection_offset_.push_back(static_cast<int>(detection_to_.size()));
  }
  // The blocked facets' conditions are label-independent (cell_constraints: an exit label only drops its exit side's).
  blocked_offset_.push_back(0);
  for (int c = 0; c < g.cells; ++c) {
    const std::size_t first = blocked_.size();
    if (polar_) {
      const int S = polar_->sectors();
      const CellIndex ci{c / S + 1, c % S + 1};
      const formation::CellConstraints cc = formation::cell_constraints(*polar_, ci, formation::ControlLabel::C0);
      for (int m = 0; m < 4; ++m)
        for (const formation::VertexConstraint& k : cc.at[static_cast<std::size_t>(m)]) {
          auto it = std::find_if(blocked_.begin() + static_cast<std::ptrdiff_t>(first), blocked_.end(),
                                 [&](const BlockedFacet& b) { return b.side == static_cast<int>(k.edge) && (b.normal - k.c).norm() < 1e-12; });
          if (it == blocked_.end()) {
            BlockedFacet b;
            b.side = static_cast<int>(k.edge);
            b.normal = k.c;
            const int dr = k.edge == formation::Edge::RPlus ? 1 : k.edge == formation::Edge::RMinus ? -1 : 0;
            const int dt = k.edge == formation::Edge::ThetaPlus ? 1 : k.edge == formation::Edge::ThetaMinus ? -1 : 0;
            const CellIndex n = polar_->across(ci, dr, dt);
            b.neighbour = n.ring == 0 ? -1 : (n.ring - 1) * S + (n.sector - 1);
            blocked_.push_back(b);
            it = blocked_.end() - 1;
          }
          it->vertices |= 1u << m;
        }
    } else {
      const int S = sphere_->sectors(), K = sphere_->cones();
      const SphericalCellIndex ci{c / (S * K) + 1, (c / K) % S + 1, c % K + 1};
      const formation::CellFacets3 cf = formation::cell_facets(*sphere_, ci);
      for (int f = 0; f < cf.count; ++f) {
        BlockedFacet b;
        b.facet = cf.facet[static_cast<std::size_t>(f)];
        b.side = static_cast<int>(b.facet.facet);
        b.vertices = cf.vertices[static_cast<std::size_t>(f)];
        SphericalCellIndex n = ci;
        switch (b.facet.facet) {
          case formation::Facet::RPlus: ++n.ring; break;
          case formation::Facet::RMinus: --n.ring; break;
          case formation::Facet::ThetaPlus: n.sector = n.sector % S + 1; break;
          case formation::Facet::ThetaMinus: n.sector = (n.sector + S - 2) % S + 1; break;
          case formation::Facet::PhiPlus: ++n.cone; break;
          case formation::Facet::PhiMinus: --n.cone; break;
        }
        const bool inside = n.ring >= 1 && n.ring <= sphere_->rings() && n.cone >= 1 && n.cone <= K;
        b.neighbour = inside ? ((n.ring - 1) * S + (n.sector - 1)) * K + (n.cone - 1) : -1;
        blocked_.push_back(b);
      }
    }
    blocked_offset_.push_back(static_cast<int>(blocked_.size()));
  }
  for (const std::string& name : g.labels) {
    int side = -1;
    if (polar_) {
      if (const auto l = formation::parse_label(name))
        if (const auto e = formation::exit_edge(*l)) side = static_cast<int>(*e);
    } else {
      for (formation::Label3 l : formation::kAllLabels3)
        if (formation::to_string(l) == name)
          if (const auto f = formation::exit_facet(l)) side = static_cast<int>(*f);
    }
    exit_side_.push_back(side);
  }
}

bool FormationInterface::keeps_blocked_facets(int cell, int label, int m, const Eigen::Vector3d& u, int after_state) const noexcept {
  const SupervisorTable& s = g_.supervisor;
  for (int k = blocked_offset_[static_cast<std::size_t>(cell)]; k < blocked_offset_[static_cast<std::size_t>(cell) + 1]; ++k) {
    const BlockedFacet& b = blocked_[static_cast<std::size_t>(k)];
    if (!(b.vertices >> m & 1u) || b.side == exit_side_[static_cast<std::size_t>(label)]) continue;
    // A crossing the supervisor expects next is in the model (e.g. any ring-1 crossing under C0, the keep elements).
    bool expected = false;
    if (b.neighbour >= 0 && after_state >= 0)
      for (int e = s.offset[static_cast<std::size_t>(after_state)]; e < s.offset[static_cast<std::size_t>(after_state) + 1] && !expected; ++e)
        expected = s.region[static_cast<std::size_t>(s.edge_next[static_cast<std::size_t>(e)])] == b.neighbour;
    if (expected) continue;
    const double v = polar_ ? b.normal.dot(u.head<2>()) : formation::facet_max(b.facet, u);
    if (!(v < 0)) return false;
  }
  return true;
}

int FormationInterface::expected_detection_within_band(const Eigen::Vector3d& rel) const noexcept {
  const SupervisorTable& s = g_.supervisor;
  const auto x = static_cast<std::size_t>(stepper_.state());
  int best = -1;
  double best_distance = g_.detection_band_m;
  for (int k = s.offset[x]; k < s.offset[x + 1]; ++k) {
    const int e = s.edge_event[static_cast<std::size_t>(k)];
    const auto ue = static_cast<std::size_t>(e);
    if (s.event_kind[ue] != SupervisorTable::EventKind::Detection) continue;
    if (s.detection_to[ue] == confirmed_ || (s.detection_from[ue] >= 0 && s.detection_from[ue] != confirmed_)) continue;
    const double d = distance_to_cell(rel, s.detection_to[ue]);
    if (d < best_distance) best = e, best_distance = d;
  }
  return best;
}

int FormationInterface::detection_event(int from, int to) const noexcept {
  for (int k = detection_offset_[from]; k < detection_offset_[from + 1]; ++k)
    if (detection_to_[k] == to) return detection_event_[k];
  return -1;
}

int FormationInterface::locate(const Eigen::Vector3d& x, bool& outside, int& ring, int& sector, int& cone) const noexcept {
  // Beyond the control horizon the point is pulled radially just inside it (cell_of would throw there).
  const double r = g_.spherical ? x.norm() : x.head<2>().norm();
  const double limit = g_.R_m * (1 - 1e-9);
  outside = r > limit;
  const Eigen::Vector3d p = outside ? Eigen::Vector3d(x * (limit / r)) : x;
  if (polar_) {
    const CellIndex c = polar_->cell_of(p.head<2>());
    ring = c.ring, sector = c.sector, cone = 1;
    return (c.ring - 1) * polar_->sectors() + (c.sector - 1);
  }
  const SphericalCellIndex c = sphere_->cell_of(p);
  ring = c.ring, sector = c.sector, cone = c.cone;
  return ((c.ring - 1) * sphere_->sectors() + (c.sector - 1)) * sphere_->cones() + (c.cone - 1);
}

double FormationInterface::distance_to_cell(const Eigen::Vector3d& x, int cell) const noexcept {
  if (polar_) {
    const int S = polar_->sectors();
    return polar_->distance_to_cell({cell / S + 1, cell % S + 1}, x.head<2>());
  }
  const int S = sphere_->sectors(), K = sphere_->cones();
  return sphere_->distance_to_cell({cell / (S * K) + 1, (cell / K) % S + 1, cell % K + 1}, x);
}

FormationInterface::Vertex FormationInterface::vertex_position(int cell, int m) const noexcept {
  if (polar_) {
    const int S = polar_->sectors();
    const Eigen::Vector2d v = polar_->vertex({cell / S + 1, cell % S + 1}, m);
    return {v.x(), v.y(), 0};
  }
  const int S = sphere_->sectors(), K = sphere_->cones();
  return sphere_->vertex({cell / (S * K) + 1, (cell / K) % S + 1, cell % K + 1}, m);
}

namespace {

// Theorem 9's rotation from a to b, s in [0, 1]: the direction turns along the
// shortest arc, the magnitude moves linearly (both ends lie in the velocity bound, so every step does).
// Opposite directions have no shortest arc: a planar (2-D) field turns about the vertical, so it stays
// in the plane (before, it turned through the vertical and commanded up to v_max of climb in 2-D).
Eigen::Vector3d rotate(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s, bool planar) noexcept {
  const double ra = a.norm(), rb = b.norm(), r = (1 - s) * ra + s * rb;
  if (ra < 1e-12 || rb < 1e-12) return (1 - s) * a + s * b;
  const Eigen::Vector3d ua = a / ra, ub = b / rb;
  const double c = std::clamp(ua.dot(ub), -1.0, 1.0), angle = std::acos(c);
  if (angle < 1e-9) return r * ub;
  Eigen::Vector3d axis = ua.cross(ub);
  if (axis.norm() < 1e-12) {  // opposite: turn about an axis perpendicular to a (2-D: the vertical)
    axis = planar ? Eigen::Vector3d::UnitZ() : ua.cross(std::abs(ua.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX());
  }
  axis.normalize();
  const double t = s * angle;
  const Eigen::Vector3d u = ua * std::cos(t) + axis.cross(ua) * std::sin(t) + axis * axis.dot(ua) * (1 - std::cos(t));
  return r * u;
}

}  // namespace

void FormationInterface::set_offset(const Eigen::Vector3d& offset) noexcept {
  if (started_ && offset != offset_) {
    started_ = alarm_active_ = false;
    field_cell_ = label_ = -1;
  }
  offset_ = offset;
}

void FormationInterface::set_field(double t, int cell, int label, int after_state) noexcept {
  if (cell == field_cell_ && label == label_) return;
  const int entry = label < 0 ? -1 : g_.entry_of[static_cast<std::size_t>(cell) * g_.labels.size() + static_cast<std::size_t>(label)];
  std::array<Vertex, kMaxVertices> values;
  values.fill(Vertex::Zero());  // Eigen leaves its vectors uninitialised; 2-D values have z = 0
  for (int m = 0; m < g_.vertices && entry >= 0; ++m)
    for (int d = 0; d < g_.dim; ++d) values[m](d) = g_.values[(static_cast<std::size_t>(entry) * g_.vertices + m) * g_.dim + d];
  // The value each new vertex has now: where it is a vertex of the previous field too, what that field shows there.
  std::array<Vertex, kMaxVertices> shown = values;
  if (field_cell_ >= 0) {
    const double s = std::min(1.0, (t - switch_t_) / g_.smoothing_s);
    for (int m = 0; m < g_.vertices; ++m) {
      const Vertex p = vertex_position(cell, m);
      for (int k = 0; k < g_.vertices; ++k) {
        if (field_cell_ == cell && k != m) continue;  // a new label in the same cell: vertex by vertex
        if ((vertex_position(field_cell_, k) - p).norm() > 1e-9 * g_.R_m) continue;
        shown[m] = rotate(old_[k], new_[k], s, polar_.has_value());
        if (entry >= 0 && !keeps_blocked_facets(cell, label, m, shown[m], after_state)) shown[m] = values[m], ++blend_cuts_;
        break;
      }
    }
  }
  old_ = shown;
  new_ = values;
  switch_t_ = t;
  field_cell_ = cell;
  label_ = label;
}

Eigen::Vector3d FormationInterface::field(double t, const Eigen::Vector3d& x) const noexcept {
  const double s = std::min(1.0, std::max(0.0, (t - switch_t_) / g_.smoothing_s));
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  if (polar_) {
    const int S = polar_->sectors();
    // Clamped to the cell: between a crossing and its detection (tau_d) the estimate is already outside the
    // field's cell, where the multi-affine field extrapolates past the vertex values and with them past the
    // velocity bound (found by a campaign: up to 0.5 m/s over v_max = 1 m/s); at the nearest point of the
    // cell the field is a convex combination of vertex values, so within the bound the table certifies.
    const Eigen::Vector2d l = polar_->local_coordinates_clamped({field_cell_ / S + 1, field_cell_ % S + 1}, x.head<2>());
    const auto w = formation::multi_affine_weights(l(0), l(1));
    for (int m = 0; m < 4; ++m) u += w[m] * rotate(old_[m], new_[m], s, true);
  } else {
    const int S = sphere_->sectors(), K = sphere_->cones();
    const Eigen::Vector3d l =
        sphere_->local_coordinates_clamped({field_cell_ / (S * K) + 1, (field_cell_ / K) % S + 1, field_cell_ % K + 1}, x);
    const auto w = formation::multi_affine_weights_3d(l(0), l(1), l(2));
    for (int m = 0; m < 8; ++m) u += w[m] * rotate(old_[m], new_[m], s, false);
  }
  return u;
}

const char* to_string(LeaderDrop d) noexcept {
  switch (d) {
    case LeaderDrop::None: return "taken";
    case LeaderDrop::NonFinite: return "non-finite";
    case LeaderDrop::Future: return "from the future";
    case LeaderDrop::NotNewer: return "not newer";
    case LeaderDrop::Implausible: return "implausible jump";
    case LeaderDrop::NotReference: return "not the reference";
  }
  return "?";
}

LeaderDrop take_leader_state(LeaderLink& link, double time_s, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity, double now,
                             double max_lead_s, double max_speed_m_s, double jump_allowance_m) noexcept {
  if (!std::isfinite(time_s) || !position.allFinite() || !velocity.allFinite()) return LeaderDrop::NonFinite;
  if (time_s > now + max_lead_s) return LeaderDrop::Future;
  if (link.received && time_s <= link.time_s) return LeaderDrop::NotNewer;
  if (link.received && (position - link.position).norm() > max_speed_m_s * (time_s - link.time_s) + jump_allowance_m)
    return LeaderDrop::Implausible;
  link.received = true;
  link.time_s = time_s;
  link.position = position;
  link.velocity = velocity;
  return LeaderDrop::None;
}

FormationInterface::Output FormationInterface::step(double t, const StateEstimate& own, const LeaderLink& leader) noexcept {
  Output out;
  if (!leader.received) return out;  // NeverHeard: nothing to fly relative to
  const double age = t - leader.time_s;
  // A leader state that cannot be flown relative to (non-finite, or stamped
  // further in the future than the link may lead: a forged or corrupted time
  // would keep the link "fresh" for ever) counts as a lost link.
  if (!leader.position.allFinite() || !leader.velocity.allFinite() || !std::isfinite(age) || age < -o_.link_hold_s) {
    out.link = LinkState::Lost;
    return out;
  }
  out.link = age > o_.link_lost_s ? LinkState::Lost : age > o_.link_hold_s ? LinkState::Holding : LinkState::Fresh;
  if (out.link == LinkState::Lost) return out;
  // A non-finite estimate (the monitor faults this tick: NonFiniteSensor) has no cell to be located in:
  // the follower flies the leader's velocity, as while the link holds, and nothing else is judged.
  if (!own.position.allFinite()) {
    out.velocity = leader.velocity;
    return out;
  }
  const Eigen::Vector3d leader_now = leader.position + leader.velocity * std::max(0.0, age);
  // The partition frame: 2-D (north, east); 3-D the thesis's NED (z down).
  Eigen::Vector3d rel = own.position - (leader_now + offset_);
  Eigen::Vector3d leader_rel = -offset_;
  if (g_.spherical) rel.z() = -rel.z(), leader_rel.z() = -leader_rel.z();
  else rel.z() = 0, leader_rel.z() = 0;
  out.relative = rel;
  out.distance = rel.norm();
  int ring = 0, sector = 0, cone = 0;
  const int cell = locate(rel, out.outside_horizon, ring, sector, cone);

  if (!started_) {
    started_ = true;
    confirmed_ = candidate_ = cell;
    stepper_.reset(g_.supervisor.initial_by_cell[cell]);
    last_command_ = t;
  } else if (cell != confirmed_) {
    if (cell != candidate_) candidate_ = cell, candidate_since_ = t;
    // Confirmed once the new region has held for tau_d and the estimate is the detection band past the cell it
    // left: GPS error alone, moving the estimate to and fro across an edge, confirms nothing (hysteresis).
    if (t - candidate_since_ >= g_.tau_d_s - 1e-9 && distance_to_cell(rel, confirmed_) >= g_.detection_band_m) {
      // d(confirmed>cell) if the supervisor expects it, else d(*>cell) if it is keeping the formation in ring 1.
      const int e = detection_event(confirmed_, cell), keep = keep_entry_event_[static_cast<std::size_t>(cell)];
      int entered = cell;
      if ((e < 0 || stepper_.step(e) != StepResult::Ok) && (keep < 0 || stepper_.step(keep) != StepResult::Ok)) {
        // The estimate is the band past the cell it left but within the band of a cell the supervisor expects
        // (a crossing near a vertex, the estimate's error carrying it into the neighbour): the band that stops
        // GPS error confirming a crossing also stops it naming the wrong cell, so the expected one is entered.
        const int expected = expected_detection_within_band(rel);
        if (expected >= 0) {
          stepper_.step(expected);
          entered = g_.supervisor.detection_to[static_cast<std::size_t>(expected)];
          candidate_ = entered;  // a crossing on into `cell` waits tau_d afresh and the band past `entered`
        } else {
          stepper_.reset(g_.supervisor.initial_by_cell[cell]);  // not what the supervisor expected: restart it in this cell
          ++resyncs_;
        }
      }
      confirmed_ = entered;
      out.detection = true;
      last_crossing_ = candidate_since_;
      alarm_active_ = false;
    }
  } else {
    candidate_ = cell;
  }
  // Collision alarm: the leader on the way in (same sector, an inner ring), answered at once. The DES
  // admits C in region states only, i.e. on entering a region, before its command is issued.
  const SupervisorTable& s = g_.supervisor;
  if (s.region[stepper_.state()] >= 0 && ring > 1 && alarm_event_ >= 0) {
    bool outside = false;
    int leader_ring = 0, leader_sector = 0, leader_cone = 0;
    locate(leader_rel, outside, leader_ring, leader_sector, leader_cone);
    const bool on_the_way = leader_sector == sector && leader_cone == cone && leader_ring < ring;
    if (on_the_way && !alarm_active_ && stepper_.step(alarm_event_) == StepResult::Ok) alarm_active_ = out.alarm = true;
  }
  const int command = stepper_.command();
  const int label = command >= 0 ? s.event_label[command] : label_;
  if (command >= 0 && s.region[stepper_.state()] >= 0) {
    const int before = label_;
    const int before_cell = field_cell_;
    set_field(t, confirmed_, label, stepper_.next(command));
    if (label_ != before || field_cell_ != before_cell) last_command_ = t;
    // The command moves the supervisor into the detection element it expects next.
    stepper_.step(command);
  } else if (field_cell_ < 0) {
    set_field(t, confirmed_, label, -1);
  }
  Eigen::Vector3d u = field(t, rel);
  if (g_.spherical) u.z() = -u.z();  // NED back to z up
  out.velocity = leader.velocity + u;
  if (!g_.spherical) out.desired_height = leader_now.z() + offset_.z();
  out.cell = confirmed_;
  out.ring = ring;
  out.label = label_;
  out.supervisor_state = stepper_.state();
  out.last_crossing_s = last_crossing_;
  out.last_command_s = last_command_;
  out.resynchronisations = resyncs_;
  out.blend_cuts = blend_cuts_;
  return out;
}

}  // namespace hfc::flight
