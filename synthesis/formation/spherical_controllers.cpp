#include "synthesis/formation/spherical_controllers.hpp"

#include <cmath>
#include <limits>

namespace hfc::formation {
namespace {
constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d e_r(double th, double ph) { return {std::sin(ph) * std::cos(th), std::sin(ph) * std::sin(th), -std::cos(ph)}; }
Eigen::Vector3d e_theta(double th) { return {-std::sin(th), std::cos(th), 0.0}; }
Eigen::Vector3d e_phi(double th, double ph) { return {std::cos(ph) * std::cos(th), std::cos(ph) * std::sin(th), std::sin(ph)}; }

bool angle_in(double x, double a, double b) {  // x in [a, b] modulo 2 pi
  const double w = b - a;
  double d = std::fmod(x - a, 2 * kPi);
  if (d < 0) d += 2 * kPi;
  return d <= w;
}
// max / min over theta in [a, b] of cos(theta - psi)
double max_cos(double psi, double a, double b) {
  return angle_in(psi, a, b) ? 1.0 : std::max(std::cos(a - psi), std::cos(b - psi));
}
double min_cos(double psi, double a, double b) {
  return angle_in(psi + kPi, a, b) ? -1.0 : std::min(std::cos(a - psi), std::cos(b - psi));
}

double sign_of(const FacetCondition& f) {
  const bool positive_facet = f.facet == Facet::RPlus || f.facet == Facet::ThetaPlus || f.facet == Facet::PhiPlus;
  return (positive_facet ? 1.0 : -1.0) * (f.exit_condition ? -1.0 : 1.0);
}

std::array<int, 4> facet_vertices(Facet f) {
  switch (f) {
    case Facet::RPlus: return {1, 3, 5, 7};
    case Facet::RMinus: return {0, 2, 4, 6};
    case Facet::ThetaPlus: return {2, 3, 6, 7};
    case Facet::ThetaMinus: return {0, 1, 4, 5};
    case Facet::PhiPlus: return {4, 5, 6, 7};
    default: return {0, 1, 2, 3};
  }
}

}  // namespace

std::optional<Facet> exit_facet(Label3 l) {
  switch (l) {
    case Label3::CrPlus: return Facet::RPlus;
    case Label3::CrMinus: return Facet::RMinus;
    case Label3::CthetaPlus: return Facet::ThetaPlus;
    case Label3::CthetaMinus: return Facet::ThetaMinus;
    case Label3::CphiPlus: return Facet::PhiPlus;
    case Label3::CphiMinus: return Facet::PhiMinus;
    default: return std::nullopt;
  }
}

std::string to_string(Label3 l) {
  switch (l) {
    case Label3::C0: return "C0";
    case Label3::CrPlus: return "Cr+";
    case Label3::CrMinus: return "Cr-";
    case Label3::CthetaPlus: return "Ctheta+";
    case Label3::CthetaMinus: return "Ctheta-";
    case Label3::CphiPlus: return "Cphi+";
    default: return "Cphi-";
  }
}

std::string to_string(Facet f) {
  switch (f) {
    case Facet::RPlus: return "F_r+";
    case Facet::RMinus: return "F_r-";
    case Facet::ThetaPlus: return "F_theta+";
    case Facet::ThetaMinus: return "F_theta-";
    case Facet::PhiPlus: return "F_phi+";
    default: return "F_phi-";
  }
}

bool label_allowed(const SphericalPartition& p, const SphericalCellIndex& c, Label3 l) {
  if (l == Label3::CrMinus && c.ring == 1) return false;
  if (l == Label3::CrPlus && c.ring == p.rings()) return false;
  if (l == Label3::CphiMinus && c.cone == 1) return false;
  if (l == Label3::CphiPlus && c.cone == p.cones()) return false;
  return true;
}

FacetCondition::Trig facet_trig(const FacetCondition& f) {
  return {std::cos(f.th_a), std::sin(f.th_a), std::cos(f.th_b), std::sin(f.th_b),
          std::cos(f.ph_a), std::sin(f.ph_a), std::cos(f.ph_b), std::sin(f.ph_b)};
}

namespace {
// Is the direction (x, y) within the arc from angle a to angle b (counter-clockwise,
// width at most pi), given as unit vectors (ca, sa), (cb, sb)? Boundaries included.
bool direction_in_arc(double x, double y, double ca, double sa, double cb, double sb) {
  return ca * y - sa * x >= 0 && x * sb - y * cb >= 0;
}
// max / min over theta in [a, b] of cos(theta - psi), with (ux, uy) = (cos psi, sin psi) |u_h|:
// 1 (or -1) where psi (or psi + pi) lies in the arc, else the better end.
double max_cos_arc(double ux, double uy, double uh, const FacetCondition::Trig& t) {
  if (direction_in_arc(ux, uy, t.c_th_a, t.s_th_a, t.c_th_b, t.s_th_b)) return 1.0;
  return std::max(t.c_th_a * ux + t.s_th_a * uy, t.c_th_b * ux + t.s_th_b * uy) / uh;
}
double min_cos_arc(double ux, double uy, double uh, const FacetCondition::Trig& t) {
  if (direction_in_arc(-ux, -uy, t.c_th_a, t.s_th_a, t.c_th_b, t.s_th_b)) return -1.0;
  return std::min(t.c_th_a * ux + t.s_th_a * uy, t.c_th_b * ux + t.s_th_b * uy) / uh;
}
}  // namespace

double facet_max(const FacetCondition& f, const Eigen::Vector3d& u) {
  const double s = sign_of(f);
  const FacetCondition::Trig t = f.has_trig ? f.trig : facet_trig(f);
  // e_theta(th_a)'u
  if (f.facet == Facet::ThetaPlus || f.facet == Facet::ThetaMinus) return s * (-t.s_th_a * u.x() + t.c_th_a * u.y());
  // The arc tests below need a theta range of width <= pi: every partition of
  // at least 2 sectors. A wider one goes through the angle form.
  const bool narrow = f.th_b - f.th_a <= kPi;
  const double uh = std::sqrt(u.x() * u.x() + u.y() * u.y());
  auto extreme_cos = [&](bool want_max) {
    if (uh == 0) return 1.0;  // multiplied by |u_h| = 0
    if (narrow) return want_max ? max_cos_arc(u.x(), u.y(), uh, t) : min_cos_arc(u.x(), u.y(), uh, t);
    const double psi = std::atan2(u.y(), u.x());
    return want_max ? max_cos(psi, f.th_a, f.th_b) : min_cos(psi, f.th_a, f.th_b);
  };
  switch (f.facet) {
    case Facet::PhiPlus:
    case Facet::PhiMinus: {
      // s e_phi(th, ph)'u = s cos(ph) |u_h| cos(th - psi) + s sin(ph) u_z
      const double alpha = s * t.c_ph_a * uh;
      return alpha * extreme_cos(alpha >= 0) + s * t.s_ph_a * u.z();
    }
    default: {
      // s e_r'u = s sin(ph) |u_h| cos(th - psi) - s cos(ph) u_z; sin(ph) >= 0.
      const double P = s * uh * extreme_cos(s >= 0), Q = -s * u.z();  // maximise P sin(ph) + Q cos(ph) over [ph_a, ph_b]
      double best = std::max(P * t.s_ph_a + Q * t.c_ph_a, P * t.s_ph_b + Q * t.c_ph_b);
      // P sin + Q cos = rho cos(ph - star), (cos star, sin star) = (Q, P) / rho: the peak
      // is inside when that direction lies in the phi arc (width <= pi / 2: at least 2 cones).
      if (direction_in_arc(Q, P, t.c_ph_a, t.s_ph_a, t.c_ph_b, t.s_ph_b)) best = std::sqrt(P * P + Q * Q);
      return best;
    }
  }
}

std::vector<Eigen::Vector3d> facet_samples(const FacetCondition& f, int per_axis) {
  const double s = sign_of(f);
  std::vector<Eigen::Vector3d> out;
  auto at = [&](double a, double b, int k) { return per_axis == 1 ? 0.5 * (a + b) : a + (b - a) * k / (per_axis - 1); };
  switch (f.facet) {
    case Facet::ThetaPlus:
    case Facet::ThetaMinus: out.push_back(s * e_theta(f.th_a)); break;
    case Facet::PhiPlus:
    case Facet::PhiMinus:
      for (int k = 0; k < per_axis; ++k) out.push_back(s * e_phi(at(f.th_a, f.th_b, k), f.ph_a));
      break;
    default:
      for (int k = 0; k < per_axis; ++k)
        for (int q = 0; q < per_axis; ++q) out.push_back(s * e_r(at(f.th_a, f.th_b, k), at(f.ph_a, f.ph_b, q)));
  }
  return out;
}

CellConstraints3 cell_constraints(const SphericalPartition& p, const SphericalCellIndex& c, Label3 l) {
  CellConstraints3 out{c, l, {}};
  const double ta = p.theta(c.sector), tb = p.theta(c.sector + 1), pa = p.phi(c.cone), pb = p.phi(c.cone + 1);
  const std::optional<Facet> exit = exit_facet(l);
  const FacetCondition::Trig cell_trig = facet_trig({Facet::RPlus, false, ta, tb, pa, pb});  // once per cell, shared by its facets
  for (auto& v : out.at) v.reserve(6);  // at most one condition per facet: one allocation per vertex
  for (Facet f : {Facet::RPlus, Facet::RMinus, Facet::ThetaPlus, Facet::ThetaMinus, Facet::PhiPlus, Facet::PhiMinus}) {
    if (f == Facet::RMinus && p.r(c.ring) == 0.0) continue;
    if (f == Facet::PhiMinus && pa == 0.0) continue;
    if (f == Facet::PhiPlus && c.cone == p.cones()) continue;
    FacetCondition fc{f, exit && *exit == f, ta, tb, pa, pb};
    if (f == Facet::ThetaPlus) fc.th_a = tb;
    if (f == Facet::PhiPlus) fc.ph_a = pb;
    fc.trig = cell_trig;
    if (f == Facet::ThetaPlus) fc.trig.c_th_a = cell_trig.c_th_b, fc.trig.s_th_a = cell_trig.s_th_b;
    if (f == Facet::PhiPlus) fc.trig.c_ph_a = cell_trig.c_ph_b, fc.trig.s_ph_a = cell_trig.s_ph_b;
    fc.has_trig = true;
    if (fc.exit_condition) {
      for (int m = 0; m < 8; ++m) out.at[m].push_back(fc);
    } else {
      for (int m : facet_vertices(f)) out.at[m].push_back(fc);
    }
  }
  // Vertices that are one point (the centre, or on the polar axis) get the
  // union of their conditions, so that one value can serve them all.
  for (const auto& group : coincident_vertices(p, c)) {
    std::vector<FacetCondition> all;
    for (int m : group) all.insert(all.end(), out.at[m].begin(), out.at[m].end());
    for (int m : group) out.at[m] = all;
  }
  return out;
}

CellFacets3 cell_facets(const SphericalPartition& p, const SphericalCellIndex& c) {
  // The facets and their trigonometry as cell_constraints makes them, with no exit facet.
  const CellConstraints3 plain = cell_constraints(p, c, Label3::C0);
  CellFacets3 out;
  for (int m = 0; m < 8; ++m)
    for (const FacetCondition& f : plain.at[static_cast<std::size_t>(m)]) {
      int k = 0;
      while (k < out.count && out.facet[static_cast<std::size_t>(k)].facet != f.facet) ++k;
      if (k == out.count) out.facet[static_cast<std::size_t>(out.count++)] = f;
      out.vertices[static_cast<std::size_t>(k)] |= 1u << m;
    }
  return out;
}

double vertex_margin(const CellFacets3& cf, Label3 l, int m, const Eigen::Vector3d& u, VelocityBound::Kind kind, double v_max) {
  const bool inside = kind == VelocityBound::Kind::Ball ? u.norm() <= v_max * (1 + 1e-9) : u.cwiseAbs().maxCoeff() <= v_max * (1 + 1e-9);
  if (!inside) return -std::numeric_limits<double>::infinity();
  const std::optional<Facet> exit = exit_facet(l);
  double margin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < cf.count; ++k) {
    const FacetCondition& f = cf.facet[static_cast<std::size_t>(k)];
    if (exit && *exit == f.facet) {
      FacetCondition e = f;
      e.exit_condition = true;
      margin = std::min(margin, -facet_max(e, u) / v_max);
    } else if (cf.vertices[static_cast<std::size_t>(k)] >> m & 1u) {
      margin = std::min(margin, -facet_max(f, u) / v_max);
    }
  }
  return margin;
}

std::vector<std::vector<int>> coincident_vertices(const SphericalPartition& p, const SphericalCellIndex& c) {
  // Union-find over the 8 vertices: m ~ m' when they are the same point.
  std::array<int, 8> root{0, 1, 2, 3, 4, 5, 6, 7};
  const auto find = [&](int m) {
    while (root[m] != m) m = root[m];
    return m;
  };
  std::array<Eigen::Vector3d, 8> v;  // each vertex once: vertex() is trigonometry, and the onboard judge calls this per entry
  for (int m = 0; m < 8; ++m) v[static_cast<std::size_t>(m)] = p.vertex(c, m);
  for (int a = 0; a < 8; ++a)
    for (int b = a + 1; b < 8; ++b)
      if ((v[static_cast<std::size_t>(a)] - v[static_cast<std::size_t>(b)]).norm() <= 1e-9 * p.horizon_radius()) root[find(b)] = find(a);
  std::vector<std::vector<int>> groups;
  for (int m = 0; m < 8; ++m) {
    if (find(m) != m) continue;
    std::vector<int> g;
    for (int q = 0; q < 8; ++q)
      if (find(q) == m) g.push_back(q);
    if (g.size() > 1) groups.push_back(g);
  }
  return groups;
}

double vertex_margin(const std::vector<FacetCondition>& cs, const Eigen::Vector3d& u, VelocityBound::Kind kind,
                     double v_max) {
  const bool inside = kind == VelocityBound::Kind::Ball ? u.norm() <= v_max * (1 + 1e-9)
                                                        : u.cwiseAbs().maxCoeff() <= v_max * (1 + 1e-9);
  if (!inside) return -std::numeric_limits<double>::infinity();
  double m = std::numeric_limits<double>::infinity();
  for (const auto& f : cs) m = std::min(m, -facet_max(f, u) / v_max);
  return m;
}

Eigen::Vector3d progress_direction(const SphericalPartition& p, const SphericalCellIndex& c, Label3 l) {
  const double th = p.theta(c.sector) + 0.5 * (p.theta(c.sector + 1) - p.theta(c.sector));
  const double ph = 0.5 * (p.phi(c.cone) + p.phi(c.cone + 1));
  switch (l) {
    case Label3::CrPlus: return e_r(th, ph);
    case Label3::CrMinus: return -e_r(th, ph);
    case Label3::CthetaPlus: return e_theta(p.theta(c.sector + 1));
    case Label3::CthetaMinus: return -e_theta(p.theta(c.sector));
    case Label3::CphiPlus: return e_phi(th, p.phi(c.cone + 1));
    case Label3::CphiMinus: return -e_phi(th, p.phi(c.cone));
    default: return Eigen::Vector3d::Zero();
  }
}

}  // namespace hfc::formation
