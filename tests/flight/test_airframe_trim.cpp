// The model's trim attitude (flight/airframe.hpp): read from the model file,
// part of its digest, and the attitude at which the stack reads the tracked
// outputs, so a model whose C disagrees with its own trim is refused before
// anything is designed on it or flown.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/read_file.hpp"
#include "data_path.hpp"
#include "flight/airframe.hpp"

namespace hfc::flight {
namespace {

Airframe airframe(const std::string& name) { return load_airframe(testing::data_path(name + "/model.json")).get(); }
std::string text(const std::string& name) { return *common::read_file(testing::data_path(name + "/model.json")); }
std::string edited(std::string t, const std::string& from, const std::string& to) {
  const auto p = t.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return p == std::string::npos ? t : t.replace(p, from.size(), to);
}

TEST(AirframeTrim, IsReadFromTheModelAndIsPartOfItsDigestOnlyWhereDeclared) {
  const Airframe lynx = airframe("lynx"), helion = airframe("helion");
  EXPECT_DOUBLE_EQ(lynx.trim_phi_rad, -0.05340967732149532);
  EXPECT_DOUBLE_EQ(lynx.trim_theta_rad, 0.05953921805027291);
  EXPECT_EQ(helion.trim_phi_rad, 0);
  EXPECT_EQ(helion.trim_theta_rad, 0);
  // Declaring a trim (even the level one) changes the digest: a set designed on the
  // undeclared model is not silently bound to a model that now says more.
  const std::string level = edited(text("helion"), "\"servo_limit_rad\": 0.5,", "\"servo_limit_rad\": 0.5, \"trim_attitude_rad\": {\"phi\": 0, \"theta\": 0},");
  const AirframeLoad l = parse_airframe(level, "level.json");
  ASSERT_TRUE(l) << l.error;
  EXPECT_NE(l->model_digest, helion.model_digest);
  const AirframeLoad other = parse_airframe(edited(text("lynx"), "0.05953921805027291", "0.05953921805027292"), "lynx2.json");
  ASSERT_TRUE(other) << other.error;
  EXPECT_NE(other->model_digest, lynx.model_digest);
}

TEST(AirframeTrim, RefusesATrimThatIsNoHoverOrMalformedNamingTheField) {
  const std::string t = text("lynx");
  const std::pair<std::string, std::string> cases[] = {
      {edited(t, "0.05953921805027291", "0.6"), "/trim_attitude_rad/theta: must lie within 0.5 rad"},
      {edited(t, "-0.05340967732149532", "-0.51"), "/trim_attitude_rad/phi: must lie within 0.5 rad"},
      {edited(t, "\"phi\": -0.05340967732149532,", ""), "/trim_attitude_rad: missing field \"phi\""},
      {edited(t, "\"theta\": 0.05953921805027291", "\"theta\": 0.05953921805027291, \"psi\": 0"), "/trim_attitude_rad/psi: unknown field"},
      {edited(t, "0.05953921805027291", "\"3.4 deg\""), "/trim_attitude_rad/theta"},
  };
  for (const auto& [bad, field] : cases) {
    const AirframeLoad r = parse_airframe(bad, "model.json");
    EXPECT_FALSE(r) << field;
    EXPECT_NE(r.error.find("model.json: " + field), std::string::npos) << r.error;
  }
}

// The shipped airframes' tracked outputs are their trims' kinematics; one read at
// the wrong attitude is refused, named down to the C entry.
TEST(AirframeTrim, TheTrackedOutputsMustBeTheKinematicsAtTheModelsTrim) {
  for (const char* name : {"helion", "synthetic_coupled", "lynx"}) EXPECT_EQ(check_airframe_fits_stack(airframe(name)), "") << name;
  // The Lynx read as level: its forward output mixes in w (-sin theta0 cos phi0).
  Airframe level_lynx = airframe("lynx");
  level_lynx.trim_phi_rad = level_lynx.trim_theta_rad = 0;
  const std::string e = check_airframe_fits_stack(level_lynx);
  EXPECT_NE(e.find("/subsystems/coupled/C/0/5: output V_forward (role u) is read as the forward velocity in the heading frame"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 1, the model has 0.998228"), std::string::npos) << e;
  // The Lynx tracking body w as its climb rate (6.8 m of climb in a 2-minute line): refused.
  Airframe body_w = airframe("lynx");
  body_w.subsystems[0].C.row(2).setZero();
  body_w.subsystems[0].C(2, 7) = 1;
  EXPECT_NE(check_airframe_fits_stack(body_w).find("/C/2/5: output H_dot (role w) is read as the climb rate"), std::string::npos)
      << check_airframe_fits_stack(body_w);
  // The HeLion declared trimmed while its C selects the body velocities.
  Airframe tilted = airframe("helion");
  tilted.trim_theta_rad = 0.05;
  const std::string t = check_airframe_fits_stack(tilted);
  EXPECT_NE(t.find("output V_zb (role w) is read as the climb rate"), std::string::npos) << t;
  EXPECT_NE(t.find("needs the state of role u"), std::string::npos) << t;  // V_xb lives in the other subsystem
  // The heading-rate row: r alone is the body rate, not psi' at a trim.
  Airframe yaw = airframe("lynx");
  yaw.subsystems[0].C.row(3).setZero();
  yaw.subsystems[0].C(3, 4) = 1;
  EXPECT_NE(check_airframe_fits_stack(yaw).find("/C/3/3: output psi_dot (role r) is read as the heading rate"), std::string::npos)
      << check_airframe_fits_stack(yaw);
}

// Over random trims: C built as the kinematics at the trim passes, and any one
// entry moved by more than the tolerance is refused, naming that entry.
TEST(AirframeTrim, PropertyAnyEntryOffTheKinematicsIsRefusedAndNamed) {
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> angle(-0.5, 0.5), shift(2e-6, 0.1), sign(-1, 1);
  Airframe a = airframe("synthetic_coupled");  // states u v w p q r phi theta; outputs u v w r
  AirframeSubsystem& s = a.subsystems[0];
  for (int trial = 0; trial < 200; ++trial) {
    const double ph = angle(rng), th = angle(rng), sf = std::sin(ph), cf = std::cos(ph), st = std::sin(th), ct = std::cos(th);
    a.trim_phi_rad = ph, a.trim_theta_rad = th;
    s.C.setZero();
    s.C.row(0).head<3>() << ct, st * sf, -st * cf;
    s.C.row(1).head<3>() << 0, cf, sf;
    s.C.row(2).head<3>() << st, -ct * sf, ct * cf;
    s.C(3, 4) = sf / ct, s.C(3, 5) = cf / ct;
    ASSERT_EQ(check_tracked_outputs_at_trim(a), "") << "trial " << trial;
    const int i = static_cast<int>(rng() % 4), j = static_cast<int>(rng() % 8);
    s.C(i, j) += (sign(rng) < 0 ? -1 : 1) * shift(rng);
    const std::string e = check_tracked_outputs_at_trim(a);
    EXPECT_NE(e.find("/C/" + std::to_string(i) + "/" + std::to_string(j) + ": "), std::string::npos) << "trial " << trial << ": " << e;
  }
}

}  // namespace
}  // namespace hfc::flight
