#include "flight/rigid_body.hpp"

#include <cmath>

#include "common/read_file.hpp"
#include "common/strict_reader.hpp"

namespace hfc::flight {

namespace json = common::json;
using json::Value;
using namespace common::strict;

std::string check_rigid_body(const RigidBody& b) {
  if (!(b.gravity_m_s2 > 0) || !std::isfinite(b.gravity_m_s2)) return "/gravity_m_s2: must be positive";
  if (!(b.mass_kg > 0) || !std::isfinite(b.mass_kg)) return "/mass_kg: must be positive";
  const Eigen::Matrix3d& J = b.inertia_kg_m2;
  if (!J.allFinite() || (J - J.transpose()).cwiseAbs().maxCoeff() > 1e-12 * J.cwiseAbs().maxCoeff())
    return "/inertia_kg_m2: must be symmetric";
  const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(J, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(e.minCoeff() > 0)) return "/inertia_kg_m2: must be positive definite";
  // Principal moments of any mass distribution satisfy I_a + I_b >= I_c.
  if (e(0) + e(1) < e(2) * (1 - 1e-12)) return "/inertia_kg_m2: principal moments break the triangle inequality (no rigid body has them)";
  if (!(b.rotor_thrust_max_n > b.mass_kg * b.gravity_m_s2) || !std::isfinite(b.rotor_thrust_max_n))
    return "/rotor_thrust_max_n: must exceed the weight mass_kg * gravity_m_s2 (the rotor must hold a hover)";
  if (!(b.servo_time_constant_s >= 0) || !std::isfinite(b.servo_time_constant_s)) return "/servo/time_constant_s: must be zero or positive";
  if (!(b.servo_rate_limit_rad_s >= 0) || !std::isfinite(b.servo_rate_limit_rad_s)) return "/servo/rate_limit_rad_s: must be zero or positive";
  if (b.servo_rate_limit_rad_s > 0 && b.servo_time_constant_s == 0)
    return "/servo/rate_limit_rad_s: a rate limit needs a servo lag (time_constant_s > 0)";
  return "";
}

RigidBodyLoad parse_rigid_body(std::string_view text, const std::string& source) {
  const json::ParseResult p = json::parse(text);
  if (!p.value) return RigidBodyLoad::refused(source + ": not valid JSON: " + p.error);
  try {
    const Value& d = *p.value;
    const At root{""};
    only_keys(d, root, {"schema", "name", "source", "provenance", "gravity_m_s2", "mass_kg", "inertia_kg_m2", "rotor_thrust_max_n", "servo",
                       "trim_attitude_rad"});
    if (string(member(d, root, "schema"), root / "schema") != "hfc.rigid_body/1") (root / "schema").fail("expected \"hfc.rigid_body/1\"");
    RigidBody b;
    b.file = source;
    b.name = string(member(d, root, "name"), root / "name");
    string(member(d, root, "source"), root / "source");
    if (!member(d, root, "provenance").is_object()) (root / "provenance").fail("expected an object");
    b.gravity_m_s2 = number(member(d, root, "gravity_m_s2"), root / "gravity_m_s2");
    b.mass_kg = number(member(d, root, "mass_kg"), root / "mass_kg");
    const At aj = root / "inertia_kg_m2";
    const Value::Array& rows = array(member(d, root, "inertia_kg_m2"), aj, 3);
    for (std::size_t i = 0; i < 3; ++i) {
      const Value::Array& r = array(rows[i], aj / i, 3);
      for (std::size_t j = 0; j < 3; ++j) b.inertia_kg_m2(static_cast<int>(i), static_cast<int>(j)) = number(r[j], aj / i / j);
    }
    b.rotor_thrust_max_n = number(member(d, root, "rotor_thrust_max_n"), root / "rotor_thrust_max_n");
    const Value& s = member(d, root, "servo");
    only_keys(s, root / "servo", {"time_constant_s", "rate_limit_rad_s"});
    b.servo_time_constant_s = number(member(s, root / "servo", "time_constant_s"), root / "servo" / "time_constant_s");
    b.servo_rate_limit_rad_s = number(member(s, root / "servo", "rate_limit_rad_s"), root / "servo" / "rate_limit_rad_s");
    // Named, not merely unknown: earlier files carried it here.
    if (d.find("trim_attitude_rad"))
      (root / "trim_attitude_rad").fail("the trim attitude is the model's, not the rigid body's: declare it in the model file (trim_attitude_rad, part of the model digest)");
    if (const std::string e = check_rigid_body(b); !e.empty()) return RigidBodyLoad::refused(source + ": " + e);
    return {std::move(b), ""};
  } catch (const Refusal& r) {
    return RigidBodyLoad::refused(source + ": " + r.what());
  }
}

RigidBodyLoad load_rigid_body(const std::string& path) {
  const auto bytes = common::read_file(path);
  if (!bytes) return RigidBodyLoad::refused(common::cannot_read(path));
  return parse_rigid_body(*bytes, path);
}

}  // namespace hfc::flight
