#include "synthesis/formation/acceleration_bound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hfc::formation {

std::vector<CellEdge> cell_edges(const PolarPartition& p, const CellIndex& c) {
  const double dth = p.sector_width(), r_in = p.r(c.ring), r_out = p.r(c.ring + 1);
  std::vector<CellEdge> out = {{0, 1, true, p.ring_width()}, {2, 3, true, p.ring_width()}, {1, 3, false, r_out * dth}};
  if (r_in > 0) out.push_back({0, 2, false, r_in * dth});
  return out;
}

double acceleration_bound(const PolarPartition& p, const CellIndex& c, const std::array<Eigen::Vector2d, 4>& u) {
  double speed = 0;
  for (const auto& v : u) speed = std::max(speed, v.norm());
  if (p.r(c.ring) == 0 && (u[2] - u[0]).norm() > 1e-9 * speed) return std::numeric_limits<double>::infinity();
  double A = 0, B = 0;
  for (const CellEdge& e : cell_edges(p, c)) {
    double& factor = e.radial ? A : B;
    factor = std::max(factor, (u[e.b] - u[e.a]).norm() / e.length_m);
  }
  return std::hypot(A, B) * speed;
}

double acceleration_for_turn_rate(double omega_max, double leader_speed_min, double max_relative_speed) {
  for (double x : {omega_max, leader_speed_min, max_relative_speed})
    if (!(x > 0) || !std::isfinite(x)) throw std::invalid_argument("acceleration_for_turn_rate: arguments must be positive and finite");
  if (!(leader_speed_min > max_relative_speed))
    throw std::invalid_argument("acceleration_for_turn_rate: the leader's least speed must exceed the largest relative speed");
  return omega_max * (leader_speed_min - max_relative_speed);
}

}  // namespace hfc::formation
