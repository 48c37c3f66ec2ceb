#pragma once
// What the nonlinear SIL plant needs beyond the linear model: the airframe as
// a rigid body (mass, inertia, gravity), its rotor's thrust limit and its
// servos as flown (lag, rate limit). Read from data/<airframe>/rigid_body.json
// (schema hfc.rigid_body/1, docs/flight.md "Nonlinear plant"), each number with
// its provenance in the file. Load time only (allocates).
#include <Eigen/Dense>
#include <string>

#include "common/load_result.hpp"

namespace hfc::flight {

struct RigidBody {
  std::string name, file;
  double gravity_m_s2 = 9.81;  ///< g of eq. (2.1); the HeLion's A2 prints 9.7807
  double mass_kg = 1;
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Identity();  ///< J of eq. (2.2), body axes (x forward, y right, z down)
  double rotor_thrust_max_n = 0;  ///< the main rotor's largest thrust; hover needs mass * g
  double servo_time_constant_s = 0;   ///< first-order servo lag; 0: the servo follows its command at once
  double servo_rate_limit_rad_s = 0;  ///< 0: no rate limit (only with no lag)
};

using RigidBodyLoad = common::LoadResult<RigidBody>;
/// Refuses, naming the file and field: an unknown or missing field, a
/// non-positive mass or gravity, an inertia that is not symmetric positive
/// definite or whose principal moments break the triangle inequality (no rigid
/// body has them), a thrust limit below hover, a negative servo lag, a rate
/// limit without a lag, a trim_attitude_rad (the trim is the model's).
RigidBodyLoad load_rigid_body(const std::string& path);
RigidBodyLoad parse_rigid_body(std::string_view text, const std::string& source);
/// "" if `b` is physically possible (the checks above); else why not.
std::string check_rigid_body(const RigidBody& b);

}  // namespace hfc::flight
