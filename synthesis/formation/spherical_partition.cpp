#include "synthesis/formation/spherical_partition.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hfc::formation {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

SphericalPartition::SphericalPartition(double R_m, int n_r, int n_theta, int n_phi, CountConvention convention)
    : R_m_(R_m) {
  if (!(R_m > 0) || !std::isfinite(R_m)) throw std::invalid_argument("R_m must be a positive finite radius");
  const int shift = convention == CountConvention::Curves ? 1 : 0;
  rings_ = n_r - shift;
  sectors_ = n_theta - shift;
  cones_ = n_phi - shift;
  if (rings_ < 1) throw std::invalid_argument("n_r = " + std::to_string(n_r) + " gives no ring");
  if (sectors_ < 2) throw std::invalid_argument("n_theta = " + std::to_string(n_theta) + " gives fewer than 2 sectors");
  if (cones_ < 2) throw std::invalid_argument("n_phi = " + std::to_string(n_phi) + " gives fewer than 2 cones");
}

double SphericalPartition::r(int i) const { return R_m_ / rings_ * (i - 1); }
double SphericalPartition::theta(int j) const { return 2 * kPi / sectors_ * (j - 1); }
double SphericalPartition::phi(int k) const { return kPi / cones_ * (k - 1); }

Eigen::Vector3d SphericalPartition::spherical(const Eigen::Vector3d& x) {
  const double r = x.norm();
  double th = std::atan2(x.y(), x.x());
  if (th < 0) th += 2 * kPi;
  const double ph = r > 0 ? std::acos(std::clamp(-x.z() / r, -1.0, 1.0)) : 0.0;
  return {r, th, ph};
}

Eigen::Vector3d SphericalPartition::cartesian(double r, double th, double ph) {
  return {r * std::sin(ph) * std::cos(th), r * std::sin(ph) * std::sin(th), -r * std::cos(ph)};
}

SphericalCellIndex SphericalPartition::cell_of(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d s = spherical(x);
  if (s[0] > R_m_ * (1 + 1e-12)) throw std::out_of_range("point outside the control horizon");
  auto index = [](double v, double width, int count) {
    return std::min(count, static_cast<int>(std::floor(v / width)) + 1);
  };
  return {index(s[0], R_m_ / rings_, rings_), index(s[1], 2 * kPi / sectors_, sectors_), index(s[2], kPi / cones_, cones_)};
}

Eigen::Vector3d SphericalPartition::vertex(const SphericalCellIndex& c, int m) const {
  return cartesian(r(c.ring + (m & 1)), theta(c.sector + ((m >> 1) & 1)), phi(c.cone + ((m >> 2) & 1)));
}

double SphericalPartition::distance_to_cell(const SphericalCellIndex& c, const Eigen::Vector3d& x) const {
  const Eigen::Vector3d s = spherical(x);
  const double lo = theta(c.sector), hi = theta(c.sector + 1);
  const double theta_excess = std::abs(std::remainder(s(1) - 0.5 * (lo + hi), 2 * M_PI)) - 0.5 * (hi - lo);
  // Between two cones about the vertical: the distance in the point's meridian half-plane, to the nearer cone.
  const double phi_excess = std::max(phi(c.cone) - s(2), s(2) - phi(c.cone + 1));
  return std::max({r(c.ring) - s(0), s(0) - r(c.ring + 1), wedge_distance(s(0) * std::sin(s(2)), theta_excess), wedge_distance(s(0), phi_excess)});
}

Eigen::Vector3d SphericalPartition::local_coordinates(const SphericalCellIndex& c, const Eigen::Vector3d& x) const {
  const Eigen::Vector3d s = spherical(x);
  double th = s[1];
  const double mid = theta(c.sector) + kPi / sectors_;
  while (th - mid > kPi) th -= 2 * kPi;
  while (th - mid < -kPi) th += 2 * kPi;
  return {(s[0] - r(c.ring)) / (R_m_ / rings_), (th - theta(c.sector)) / (2 * kPi / sectors_),
          (s[2] - phi(c.cone)) / (kPi / cones_)};
}

std::array<double, 8> multi_affine_weights_3d(double lr, double lt, double lp) {
  std::array<double, 8> w{};
  for (int m = 0; m < 8; ++m)
    w[m] = ((m & 1) ? lr : 1 - lr) * (((m >> 1) & 1) ? lt : 1 - lt) * (((m >> 2) & 1) ? lp : 1 - lp);
  return w;
}

namespace {
Eigen::Vector3d at_local_coordinates(const Eigen::Vector3d& l, const std::array<Eigen::Vector3d, 8>& u) {
  const auto w = multi_affine_weights_3d(l[0], l[1], l[2]);
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int m = 0; m < 8; ++m) out += w[m] * u[m];
  return out;
}
}  // namespace

Eigen::Vector3d interpolate(const SphericalPartition& p, const SphericalCellIndex& c, const std::array<Eigen::Vector3d, 8>& u, const Eigen::Vector3d& x) {
  return at_local_coordinates(p.local_coordinates(c, x), u);
}

Eigen::Vector3d interpolate_flown(const SphericalPartition& p, const SphericalCellIndex& c, const std::array<Eigen::Vector3d, 8>& u,
                                  const Eigen::Vector3d& x) {
  return at_local_coordinates(p.local_coordinates_clamped(c, x), u);
}

}  // namespace hfc::formation
