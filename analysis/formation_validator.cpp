#include "analysis/formation_validator.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace hfc::formation {
namespace {

std::string cell_name(const CellIndex& c) {
  return "R_{" + std::to_string(c.ring) + "," + std::to_string(c.sector) + "}";
}

// Which edge a point with local coordinates l has crossed, if any.
std::optional<Edge> crossed(const Eigen::Vector2d& l, bool inner_arc_exists) {
  if (l.x() > 1) return Edge::RPlus;
  if (l.x() < 0 && inner_arc_exists) return Edge::RMinus;
  if (l.y() > 1) return Edge::ThetaPlus;
  if (l.y() < 0) return Edge::ThetaMinus;
  return std::nullopt;
}

Eigen::Vector2d rk4(const PolarPartition& p, const CellLabelEntry& e, const Eigen::Vector2d& x, double h) {
  auto f = [&](const Eigen::Vector2d& y) { return interpolate(p, e.cell, e.u, y); };
  const Eigen::Vector2d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
  return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

}  // namespace

LabelVerdict validate_entry(const PolarPartition& p, const VelocityBound& U, const CellLabelEntry& e) {
  LabelVerdict v;
  v.cell = e.cell;
  v.label = e.label;
  v.allowed = label_allowed(p, e.cell, e.label);
  const CellConstraints cc = cell_constraints(p, e.cell, e.label);
  v.margin = std::numeric_limits<double>::infinity();
  for (int m = 0; m < 4; ++m) {
    v.vertex_margin[m] = vertex_margin(cc.at[m], e.u[m], U);
    v.margin = std::min(v.margin, v.vertex_margin[m]);
    if (v.reason.empty() && !(v.vertex_margin[m] > 0)) {
      std::ostringstream o;
      o << cell_name(e.cell) << " " << to_string(e.label) << ": at v" << m << " ";
      if (!U.contains(e.u[m])) {
        o << "u = (" << e.u[m].x() << ", " << e.u[m].y() << ") violates the velocity bound";
      } else {
        for (const auto& k : cc.at[m])
          if (!(-k.c.dot(e.u[m]) > 0)) {
            o << (k.exit_condition ? "u does not point out of the exit edge " : "u points out of ") << to_string(k.edge);
            break;
          }
      }
      v.reason = o.str();
    }
  }
  // One point, one value: coincident vertices (Remark 3) must agree, or the
  // field is two-valued there and trajectories reaching it are undefined.
  for (const auto& group : coincident_vertices(p, e.cell))
    for (int m : group)
      if ((e.u[m] - e.u[group[0]]).norm() > 1e-9 * U.v_max) {
        v.margin = std::min(v.margin, 0.0);
        if (v.reason.empty() || v.margin >= 0)
          v.reason = cell_name(e.cell) + " " + to_string(e.label) + ": v" + std::to_string(group[0]) + " and v" +
                     std::to_string(m) + " are one point (the centre) but carry different values: the field is two-valued there";
      }
  if (!v.allowed) v.reason = cell_name(e.cell) + " " + to_string(e.label) + ": not allowed by the plant (alpha)";
  if (!cc.infeasible_reason.empty() && v.reason.empty()) v.reason = cc.infeasible_reason;
  v.holds = v.allowed && cc.infeasible_reason.empty() && v.margin > 0;
  return v;
}

std::vector<LabelVerdict> validate_vertex_table(const VertexTable& t) {
  std::vector<LabelVerdict> out;
  out.reserve(t.entries.size());
  for (const auto& e : t.entries) out.push_back(validate_entry(t.partition, t.bound, e));
  return out;
}

SimulationCheck simulate_entry(const PolarPartition& p, const VelocityBound& U, const CellLabelEntry& e,
                               const SimulationOptions& o) {
  SimulationCheck s;
  s.cell = e.cell;
  s.label = e.label;
  const double size = std::max(p.ring_width(), p.r(e.cell.ring + 1) * p.sector_width());
  const double crossing = size / U.v_max;
  const std::optional<Edge> target = exit_edge(e.label);
  const double horizon = target ? (o.exit_horizon_s > 0 ? o.exit_horizon_s : 20 * crossing)
                                : (o.invariant_horizon_s > 0 ? o.invariant_horizon_s : 20 * crossing);
  const bool inner_arc = p.r(e.cell.ring) > 0;
  const int N = o.samples_per_axis;
  double total_exit = 0;
  for (int a = 0; a < N; ++a)
    for (int b = 0; b < N; ++b) {
      ++s.samples;
      const double lr = (a + 0.5) / N, lt = (b + 0.5) / N;
      const double rr = p.r(e.cell.ring) + lr * p.ring_width(), th = p.theta(e.cell.sector) + lt * p.sector_width();
      Eigen::Vector2d x(rr * std::cos(th), rr * std::sin(th));
      std::string failure;
      double t = 0;
      bool exited = false;
      while (t < horizon && failure.empty() && !exited) {
        const Eigen::Vector2d next = rk4(p, e, x, o.dt_s);
        const std::optional<Edge> edge = crossed(p.local_coordinates(e.cell, next), inner_arc);
        if (!edge) {
          x = next;
          t += o.dt_s;
          continue;
        }
        // Bisect the step to the crossing point.
        double lo = 0, hi = o.dt_s;
        for (int it = 0; it < 50; ++it) {
          const double mid = 0.5 * (lo + hi);
          (crossed(p.local_coordinates(e.cell, rk4(p, e, x, mid)), inner_arc) ? hi : lo) = mid;
        }
        const Eigen::Vector2d l = p.local_coordinates(e.cell, rk4(p, e, x, hi));
        t += hi;
        if (!target) {
          failure = "left through " + to_string(*edge) + " at t = " + std::to_string(t) + " s";
        } else if (*edge != *target) {
          failure = "left through " + to_string(*edge) + " instead of " + to_string(*target);
        } else {
          const double along = (*edge == Edge::RPlus || *edge == Edge::RMinus) ? l.y() : l.x();
          if (along < o.vertex_clearance || along > 1 - o.vertex_clearance)
            failure = "left through a vertex of " + to_string(*edge);
          else
            exited = true;
        }
      }
      if (target && !exited && failure.empty()) failure = "did not leave within " + std::to_string(horizon) + " s";
      if (failure.empty()) {
        ++s.passed;
        if (target) {
          s.worst_exit_time_s = std::max(s.worst_exit_time_s, t);
          total_exit += t;
        }
      } else if (s.first_failure.empty()) {
        std::ostringstream m;
        m << cell_name(e.cell) << " " << to_string(e.label) << " from (lambda_r, lambda_theta) = (" << lr << ", " << lt
          << "): " << failure;
        s.first_failure = m.str();
      }
    }
  if (target && s.passed) s.mean_exit_time_s = total_exit / s.passed;
  return s;
}

namespace {

Eigen::Vector3d field_3d(const SphericalPartition& p, const CellLabelEntry3& e, const Eigen::Vector3d& x) {
  return interpolate(p, e.cell, e.u, x);
}

Eigen::Vector3d rk4_3d(const SphericalPartition& p, const CellLabelEntry3& e, const Eigen::Vector3d& x, double h) {
  const Eigen::Vector3d k1 = field_3d(p, e, x), k2 = field_3d(p, e, x + 0.5 * h * k1),
                        k3 = field_3d(p, e, x + 0.5 * h * k2), k4 = field_3d(p, e, x + h * k3);
  return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

std::optional<Facet> crossed_3d(const SphericalPartition& p, const SphericalCellIndex& c, const Eigen::Vector3d& l) {
  if (l[0] > 1) return Facet::RPlus;
  if (l[0] < 0 && p.r(c.ring) > 0) return Facet::RMinus;
  if (l[2] > 1 && c.cone < p.cones()) return Facet::PhiPlus;
  if (l[2] < 0 && c.cone > 1) return Facet::PhiMinus;
  if (l[1] > 1) return Facet::ThetaPlus;
  if (l[1] < 0) return Facet::ThetaMinus;
  return std::nullopt;
}

}  // namespace

SimulationCheck3 simulate_entry_3d(const SphericalPartition& p, const VelocityBound& U, const CellLabelEntry3& e,
                                   const SimulationOptions& o) {
  SimulationCheck3 s;
  s.cell = e.cell;
  s.label = e.label;
  const double size = p.r(e.cell.ring + 1) - p.r(e.cell.ring) + p.r(e.cell.ring + 1) * (p.theta(2) - p.theta(1));
  const double crossing = size / U.v_max;
  const std::optional<Facet> target = exit_facet(e.label);
  const double horizon = target ? (o.exit_horizon_s > 0 ? o.exit_horizon_s : 20 * crossing)
                                : (o.invariant_horizon_s > 0 ? o.invariant_horizon_s : 20 * crossing);
  const int N = o.samples_per_axis;
  double total = 0;
  for (int a = 0; a < N; ++a)
    for (int b = 0; b < N; ++b)
      for (int c = 0; c < N; ++c) {
        ++s.samples;
        const double lr = (a + 0.5) / N, lt = (b + 0.5) / N, lp = (c + 0.5) / N;
        const auto lerp = [](double x0, double x1, double t) { return x0 + t * (x1 - x0); };
        Eigen::Vector3d x = SphericalPartition::cartesian(lerp(p.r(e.cell.ring), p.r(e.cell.ring + 1), lr),
                                                          lerp(p.theta(e.cell.sector), p.theta(e.cell.sector + 1), lt),
                                                          lerp(p.phi(e.cell.cone), p.phi(e.cell.cone + 1), lp));
        std::string failure;
        double t = 0;
        bool exited = false;
        while (t < horizon && failure.empty() && !exited) {
          const Eigen::Vector3d next = rk4_3d(p, e, x, o.dt_s);
          const std::optional<Facet> f = crossed_3d(p, e.cell, p.local_coordinates(e.cell, next));
          if (!f) {
            x = next;
            t += o.dt_s;
            continue;
          }
          double lo = 0, hi = o.dt_s;
          for (int it = 0; it < 50; ++it) {
            const double mid = 0.5 * (lo + hi);
            (crossed_3d(p, e.cell, p.local_coordinates(e.cell, rk4_3d(p, e, x, mid))) ? hi : lo) = mid;
          }
          const Eigen::Vector3d l = p.local_coordinates(e.cell, rk4_3d(p, e, x, hi));
          t += hi;
          if (!target) {
            failure = "left through " + to_string(*f) + " at t = " + std::to_string(t) + " s";
          } else if (*f != *target) {
            failure = "left through " + to_string(*f) + " instead of " + to_string(*target);
          } else {
            // Through the facet's interior: the other two coordinates clear of 0 and 1.
            const int along = (*f == Facet::RPlus || *f == Facet::RMinus) ? 0 : (*f == Facet::ThetaPlus || *f == Facet::ThetaMinus) ? 1 : 2;
            bool clear = true;
            for (int q = 0; q < 3; ++q)
              if (q != along) clear = clear && l[q] > o.vertex_clearance && l[q] < 1 - o.vertex_clearance;
            if (clear) exited = true;
            else failure = "left through an edge of " + to_string(*f);
          }
        }
        if (target && !exited && failure.empty()) failure = "did not leave within " + std::to_string(horizon) + " s";
        if (failure.empty()) {
          ++s.passed;
          if (target) {
            s.worst_exit_time_s = std::max(s.worst_exit_time_s, t);
            total += t;
          }
        } else if (s.first_failure.empty()) {
          std::ostringstream m;
          m << "R_{" << e.cell.ring << "," << e.cell.sector << "," << e.cell.cone << "} " << to_string(e.label)
            << " from (" << lr << ", " << lt << ", " << lp << "): " << failure;
          s.first_failure = m.str();
        }
      }
  if (target && s.passed) s.mean_exit_time_s = total / s.passed;
  return s;
}

}  // namespace hfc::formation
