#include "synthesis/formation/cell_controllers.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace hfc::formation {
namespace {
constexpr double kPi = 3.14159265358979323846;

Eigen::Vector2d radial(double th) { return {std::cos(th), std::sin(th)}; }

// Vertices on each edge (eq. 4.3 numbering).
std::array<int, 2> edge_vertices(Edge e) {
  switch (e) {
    case Edge::RPlus: return {1, 3};
    case Edge::RMinus: return {0, 2};
    case Edge::ThetaPlus: return {2, 3};
    default: return {0, 1};
  }
}

// Outer normals of an edge at its two ends (equal for a radial edge).
std::array<Eigen::Vector2d, 2> edge_normals(const PolarPartition& p, const CellIndex& c, Edge e) {
  const double a = p.theta(c.sector), b = p.theta(c.sector + 1);
  switch (e) {
    case Edge::RPlus: return {radial(a), radial(b)};
    case Edge::RMinus: return {Eigen::Vector2d(-radial(a)), Eigen::Vector2d(-radial(b))};
    case Edge::ThetaPlus: {
      const Eigen::Vector2d n(-std::sin(b), std::cos(b));
      return {n, n};
    }
    default: {
      const Eigen::Vector2d n(std::sin(a), -std::cos(a));
      return {n, n};
    }
  }
}

bool edge_exists(const PolarPartition& p, const CellIndex& c, Edge e) {
  return !(e == Edge::RMinus && p.r(c.ring) == 0.0);  // Remark 3: ring 1 has no inner arc
}

bool is_arc(Edge e) { return e == Edge::RPlus || e == Edge::RMinus; }

}  // namespace

std::string to_string(ControlLabel l) {
  switch (l) {
    case ControlLabel::C0: return "C0";
    case ControlLabel::CrPlus: return "Cr+";
    case ControlLabel::CrMinus: return "Cr-";
    case ControlLabel::CthetaPlus: return "Ctheta+";
    default: return "Ctheta-";
  }
}

std::optional<ControlLabel> parse_label(const std::string& s) {
  for (ControlLabel l : kAllLabels)
    if (to_string(l) == s) return l;
  return std::nullopt;
}

std::string to_string(Edge e) {
  switch (e) {
    case Edge::RPlus: return "E_r+";
    case Edge::RMinus: return "E_r-";
    case Edge::ThetaPlus: return "E_theta+";
    default: return "E_theta-";
  }
}

std::optional<Edge> exit_edge(ControlLabel l) {
  switch (l) {
    case ControlLabel::CrPlus: return Edge::RPlus;
    case ControlLabel::CrMinus: return Edge::RMinus;
    case ControlLabel::CthetaPlus: return Edge::ThetaPlus;
    case ControlLabel::CthetaMinus: return Edge::ThetaMinus;
    default: return std::nullopt;
  }
}

bool label_allowed(const PolarPartition& p, const CellIndex& c, ControlLabel l) {
  if (l == ControlLabel::CrMinus && c.ring == 1) return false;
  if (l == ControlLabel::CrPlus && c.ring == p.rings()) return false;
  return true;
}

bool VelocityBound::contains(const Eigen::Vector2d& u, double tol) const {
  if (kind == Kind::Ball) return u.norm() <= v_max * (1 + tol);
  return u.cwiseAbs().maxCoeff() <= v_max * (1 + tol);
}

CellConstraints cell_constraints(const PolarPartition& p, const CellIndex& c, ControlLabel l) {
  CellConstraints out{c, l, {}, {}};
  const std::optional<Edge> exit = exit_edge(l);
  for (Edge e : {Edge::RPlus, Edge::RMinus, Edge::ThetaPlus, Edge::ThetaMinus}) {
    if (!edge_exists(p, c, e)) continue;
    if (is_arc(e) && p.sector_width() >= kPi - 1e-12) {
      out.infeasible_reason = "the sector is " + std::to_string(p.sector_width()) +
                              " rad wide (>= pi): no vertex value points strictly across the whole arc " + to_string(e);
    }
    const auto normals = edge_normals(p, c, e);
    const int ends = is_arc(e) ? 2 : 1;
    if (exit && *exit == e) {
      // Theorem 3, condition 2: n(y)'u(v_m) > 0 for every vertex and every y on the exit edge.
      for (int m = 0; m < 4; ++m)
        for (int k = 0; k < ends; ++k) out.at[m].push_back({-normals[k], e, true});
    } else {
      // Theorem 2 / Theorem 3 condition 1: n(y)'u(v_m) < 0 at the edge's vertices.
      for (int m : edge_vertices(e))
        for (int k = 0; k < ends; ++k) out.at[m].push_back({normals[k], e, false});
    }
  }
  // Remark 3: in ring 1, v0 and v2 are the same point (the centre). A field of
  // x must take one value there, so both vertices get the union of their
  // conditions (and the optimiser gives them the same value).
  for (const auto& group : coincident_vertices(p, c)) {
    std::vector<VertexConstraint> all;
    for (int m : group) all.insert(all.end(), out.at[m].begin(), out.at[m].end());
    for (int m : group) out.at[m] = all;
  }
  return out;
}

std::vector<std::vector<int>> coincident_vertices(const PolarPartition& p, const CellIndex& c) {
  if (p.r(c.ring) == 0.0) return {{0, 2}};
  return {};
}

double vertex_margin(const std::vector<VertexConstraint>& cs, const Eigen::Vector2d& u, const VelocityBound& U) {
  if (!U.contains(u)) return -std::numeric_limits<double>::infinity();
  double m = std::numeric_limits<double>::infinity();
  for (const auto& k : cs) m = std::min(m, -k.c.dot(u) / U.v_max);
  return m;
}

Eigen::Vector2d progress_direction(const PolarPartition& p, const CellIndex& c, ControlLabel l) {
  const std::optional<Edge> e = exit_edge(l);
  if (!e) return Eigen::Vector2d::Zero();
  const double mid = p.theta(c.sector) + 0.5 * p.sector_width();
  switch (*e) {
    case Edge::RPlus: return radial(mid);
    case Edge::RMinus: return -radial(mid);
    default: {
      const auto n = edge_normals(p, c, *e);
      return n[0];
    }
  }
}

const CellLabelEntry& VertexTable::at(const CellIndex& c, ControlLabel l) const {
  for (const auto& e : entries)
    if (e.cell == c && e.label == l) return e;
  throw std::out_of_range("the vertex table has no entry for R_{" + std::to_string(c.ring) + "," +
                          std::to_string(c.sector) + "} label " + to_string(l));
}

}  // namespace hfc::formation
