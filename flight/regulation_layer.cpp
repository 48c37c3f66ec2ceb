#include "flight/regulation_layer.hpp"

namespace hfc::flight {

RegulationLayer::RegulationLayer(const VehicleGains& g) : limit_(g.servo_limit_rad) {
  F1_ = g.subsystems[0].F;
  G1_ = g.subsystems[0].G;
  K1_ = g.subsystems[0].K_p;
  F2_ = g.subsystems[1].F;
  G2_ = g.subsystems[1].G;
  K2_ = g.subsystems[1].K_p;
}

ServoCommand RegulationLayer::step(const StateEstimate& x, const RegulationCommand& c) noexcept {
  mode_ = c.mode;
  ServoCommand s;
  if (c.mode == RegulationMode::Start) return s;  // initialisation: servos at trim
  Eigen::Vector4d v;  // ground-frame velocity and yaw-rate demand
  if (c.mode == RegulationMode::VelocityControl) {
    v = c.reference;
  } else {
    const Eigen::Vector3d e = c.reference.head<3>() - x.position;
    v << K2_(0) * e(0), K2_(1) * e(1), K1_(0) * e(2), K1_(1) * wrap_angle(c.reference(3) - x.psi);
  }
  // Omega(Theta): the horizontal demand into the body frame, R(psi) of eq. (2.9).
  const double cp = std::cos(x.psi), sp = std::sin(x.psi);
  const Eigen::Vector2d body(cp * v(0) + sp * v(1), -sp * v(0) + cp * v(1));
  s.u1 = F1_ * x.x1 + G1_ * v.tail<2>();
  s.u2 = F2_ * x.x2 + G2_ * body;
  for (double* u : {&s.u1(0), &s.u1(1), &s.u2(0), &s.u2(1)}) {
    if (*u > limit_) *u = limit_, s.saturated = true;
    if (*u < -limit_) *u = -limit_, s.saturated = true;
  }
  return s;
}

}  // namespace hfc::flight
