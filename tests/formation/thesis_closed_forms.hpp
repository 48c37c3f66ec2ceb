#pragma once
// The thesis's closed-form vertex values (unit speed), for the validator.
#include <cmath>

#include "synthesis/formation/cell_controllers.hpp"

namespace hfc::formation::thesis {

inline Eigen::Vector2d at_angle(double a) { return {std::cos(a), std::sin(a)}; }

/// Section 4.5, C0.
inline CellLabelEntry section_4_5_c0(const PolarPartition& p, const CellIndex& c) {
  const double a = p.theta(c.sector), b = p.theta(c.sector + 1), d = b - a, pi = 3.14159265358979323846;
  return {c, ControlLabel::C0,
          {at_angle(pi / 2 + a - 0.1 * d), at_angle(pi / 2 + b + 0.1 * d), at_angle(3 * pi / 2 + b + 0.1 * d),
           at_angle(3 * pi / 2 + a - 0.1 * d)},
          {}, 0, true, {}};
}

/// Section 5.2.1.2 (the actuator block), all five labels; w = |th_j - th_j+1 + pi/2| / 2.
/// The OCR prints the C_r^- set without its caption, between C_r^+ and C_theta^+.
inline CellLabelEntry section_5_2_1_2(const PolarPartition& p, const CellIndex& c, ControlLabel l) {
  const double a = p.theta(c.sector), b = p.theta(c.sector + 1), pi = 3.14159265358979323846;
  const double w = 0.5 * std::abs(a - b + pi / 2);
  std::array<double, 4> ang{};
  switch (l) {
    case ControlLabel::C0: ang = {a + w, a + pi - w, b - w, b + pi + w}; break;
    case ControlLabel::CrPlus: ang = {a + w, a + w, b - w, b - w}; break;
    case ControlLabel::CrMinus: ang = {a + pi - w, a + pi - w, b + pi + w, b + pi + w}; break;
    case ControlLabel::CthetaPlus: ang = {a + w, a + pi - w, b + w, b + pi - w}; break;
    case ControlLabel::CthetaMinus: ang = {a - w, a + pi + w, b - w, b + pi + w}; break;
  }
  return {c, l, {at_angle(ang[0]), at_angle(ang[1]), at_angle(ang[2]), at_angle(ang[3])}, {}, 0, true, {}};
}

}  // namespace hfc::formation::thesis
