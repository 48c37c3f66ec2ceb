#include "synthesis/formation/polar_partition.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hfc::formation {
namespace {
constexpr double kTwoPi = 6.28318530717958647692;

double wrap_angle(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}
}  // namespace

CountConvention parse_count_convention(const std::string& s) {
  if (s == "curves") return CountConvention::Curves;
  if (s == "cells") return CountConvention::Cells;
  throw std::invalid_argument("count_convention must be \"curves\" or \"cells\", got \"" + s + "\"");
}

PolarPartition::PolarPartition(double R_m, int n_r, int n_theta, CountConvention convention) : R_m_(R_m) {
  if (!(R_m > 0) || !std::isfinite(R_m)) throw std::invalid_argument("R_m must be a positive finite radius");
  const int shift = convention == CountConvention::Curves ? 1 : 0;
  rings_ = n_r - shift;
  sectors_ = n_theta - shift;
  if (rings_ < 1)
    throw std::invalid_argument("n_r = " + std::to_string(n_r) + " gives no ring (minimum " +
                                std::to_string(1 + shift) + ")");
  if (sectors_ < 2)
    throw std::invalid_argument("n_theta = " + std::to_string(n_theta) + " gives fewer than 2 sectors (minimum " +
                                std::to_string(2 + shift) + ")");
}

double PolarPartition::sector_width() const { return kTwoPi / sectors_; }
double PolarPartition::r(int i) const { return ring_width() * (i - 1); }
double PolarPartition::theta(int j) const { return sector_width() * (j - 1); }

Eigen::Vector2d PolarPartition::vertex(const CellIndex& c, int m) const {
  const int m_r = m & 1, m_th = (m >> 1) & 1;
  const double rr = r(c.ring + m_r), th = theta(c.sector + m_th);
  return {rr * std::cos(th), rr * std::sin(th)};
}

CellIndex PolarPartition::cell_of(const Eigen::Vector2d& x) const {
  const double rr = x.norm();
  if (rr > R_m_ * (1 + 1e-12)) throw std::out_of_range("point outside the control horizon");
  const int i = std::min(rings_, static_cast<int>(std::floor(rr / ring_width())) + 1);
  const int j = std::min(sectors_, static_cast<int>(std::floor(wrap_angle(std::atan2(x.y(), x.x())) / sector_width())) + 1);
  return {i, j};
}

Element PolarPartition::locate(const Eigen::Vector2d& x, double tol) const {
  Element e;
  const double rr = x.norm();
  if (rr > R_m_ + tol) return e;
  if (rr < tol) {  // the centre is a vertex of every ring-1 cell
    e.kind = ElementKind::Vertex;
    e.cell = {1, 1};
    return e;
  }
  const double th = wrap_angle(std::atan2(x.y(), x.x()));
  const double fr = rr / ring_width(), ft = th / sector_width();
  const long ir = std::lround(fr), it = std::lround(ft);
  const bool on_arc = std::abs(rr - ir * ring_width()) <= tol;
  const bool on_ray = std::abs(rr * std::sin(th - it * sector_width())) <= tol && std::abs(th - it * sector_width()) < 0.5 * sector_width();
  const CellIndex c = cell_of(rr > R_m_ ? Eigen::Vector2d(x * (R_m_ / rr)) : x);
  e.cell = c;
  if (on_arc && on_ray) {
    e.kind = ElementKind::Vertex;
  } else if (on_arc && ir == rings_) {
    e.kind = ElementKind::Horizon;
    e.cell = {rings_, c.sector};
  } else if (on_arc) {
    e.kind = ElementKind::Detection;
    e.cell = {static_cast<int>(ir), c.sector};
    e.neighbour = {static_cast<int>(ir) + 1, c.sector};
  } else if (on_ray) {
    e.kind = ElementKind::Detection;
    const int j_right = static_cast<int>(it % sectors_) + 1;  // sector starting at this ray
    e.cell = {c.ring, j_right == 1 ? sectors_ : j_right - 1};
    e.neighbour = {c.ring, j_right};
  } else {
    e.kind = ElementKind::Cell;
  }
  return e;
}

Eigen::Vector2d PolarPartition::local_coordinates(const CellIndex& c, const Eigen::Vector2d& x) const {
  const double rr = x.norm();
  double th = wrap_angle(std::atan2(x.y(), x.x()));
  // unwrap into [theta_j - pi, theta_j + pi) around the cell's mid-angle
  const double mid = theta(c.sector) + 0.5 * sector_width();
  while (th - mid > kTwoPi / 2) th -= kTwoPi;
  while (th - mid < -kTwoPi / 2) th += kTwoPi;
  return {(rr - r(c.ring)) / ring_width(), (th - theta(c.sector)) / sector_width()};
}

double wedge_distance(double radius, double excess) {  // from a point `excess` rad outside a convex wedge, at `radius` from its apex
  return excess <= 0 ? 0 : excess >= M_PI / 2 ? radius : radius * std::sin(excess);
}

double PolarPartition::distance_to_cell(const CellIndex& c, const Eigen::Vector2d& x) const {
  const double rho = x.norm(), lo = theta(c.sector), hi = theta(c.sector + 1);
  const double excess = std::abs(std::remainder(std::atan2(x.y(), x.x()) - 0.5 * (lo + hi), 2 * M_PI)) - 0.5 * (hi - lo);
  return std::max({r(c.ring) - rho, rho - r(c.ring + 1), wedge_distance(rho, excess)});
}

CellIndex PolarPartition::across(const CellIndex& c, int dr, int dtheta) const {
  const int i = c.ring + dr;
  if (i < 1 || i > rings_) return {0, 0};
  int j = c.sector + dtheta;
  if (j < 1) j += sectors_;
  if (j > sectors_) j -= sectors_;
  return {i, j};
}

std::array<double, 4> multi_affine_weights(double lr, double lt) {
  std::array<double, 4> w{};
  for (int m = 0; m < 4; ++m) {
    const int m_r = m & 1, m_th = (m >> 1) & 1;
    w[m] = (m_r ? lr : 1 - lr) * (m_th ? lt : 1 - lt);
  }
  return w;
}

namespace {
Eigen::Vector2d at_local_coordinates(const Eigen::Vector2d& l, const std::array<Eigen::Vector2d, 4>& u) {
  const auto w = multi_affine_weights(l.x(), l.y());
  Eigen::Vector2d out = Eigen::Vector2d::Zero();
  for (int m = 0; m < 4; ++m) out += w[m] * u[m];
  return out;
}
}  // namespace

Eigen::Vector2d interpolate(const PolarPartition& p, const CellIndex& c, const std::array<Eigen::Vector2d, 4>& u, const Eigen::Vector2d& x) {
  return at_local_coordinates(p.local_coordinates(c, x), u);
}

Eigen::Vector2d interpolate_flown(const PolarPartition& p, const CellIndex& c, const std::array<Eigen::Vector2d, 4>& u, const Eigen::Vector2d& x) {
  return at_local_coordinates(p.local_coordinates_clamped(c, x), u);
}

}  // namespace hfc::formation
