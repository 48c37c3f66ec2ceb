// The onboard stack: composability (Definition 1) checked at assembly, mission
// files refused with the field named, Fault at any moment reaching Emergency
// within one tick, no allocation in the tick over a whole mission, and the
// same inputs giving the same outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <deque>
#include <memory>
#include <limits>
#include <random>

#include "allocation_counter.hpp"
#include "flight/coordination_layer.hpp"
#include "flight/position_hold.hpp"
#include "flight/regulation_layer.hpp"
#include "flight/linear_helicopter.hpp"
#include "flight/rigid_body_helicopter.hpp"
#include "flight/vehicle_stack.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

TEST(Composability, TheThesisLayersComposeAndABrokenSignatureIsNamed) {
  EXPECT_EQ(composability_violations(VehicleStack::signatures(false), VehicleStack::external_inputs()), "");
  EXPECT_EQ(composability_violations(VehicleStack::signatures(true), VehicleStack::external_inputs()), "");
  auto h = VehicleStack::signatures(true);
  h[3].outputs.push_back("r");         // H_F would also drive the regulation reference
  h[0].inputs.push_back("wind_gauge");  // fed by nobody
  const std::string v = composability_violations(h, VehicleStack::external_inputs());
  EXPECT_NE(v.find("H_P1 and H_F both have the output r"), std::string::npos) << v;
  EXPECT_NE(v.find("H_S1 input wind_gauge is neither another automaton's output nor an external input"), std::string::npos) << v;
}

// Remark 1: every servo command is clipped to the gain set's servo limit and
// the clip is flagged; a command within the limit passes unchanged.
TEST(RegulationLayer, ClipsEveryServoToTheLimitAndFlagsIt) {
  const VehicleGains& g = *testing::loaded_gain_set("single_vehicle").vehicle("helion");
  RegulationLayer reg(g);
  StateEstimate x;
  x.x.setZero(reg.signals().states);
  RegulationCommand c;
  c.mode = RegulationMode::VelocityControl;
  c.reference << 0.01, 0.0, 0.0, 0.0;  // a small velocity demand: no clipping
  const ServoCommand small = reg.step(x, c);
  EXPECT_FALSE(small.saturated);
  const Eigen::Vector2d u2 = g.subsystems[1].G * Eigen::Vector2d(0.01, 0.0);  // psi = 0: body = ground frame
  const int u2_at = reg.signals().subsystem[1].input_offset;
  EXPECT_NEAR(small.u(u2_at), u2(0), 1e-15);
  EXPECT_NEAR(small.u(u2_at + 1), u2(1), 1e-15);
  c.reference << 1e4, -1e4, 1e4, -1e4;  // far beyond what the servos can give
  const ServoCommand big = reg.step(x, c);
  EXPECT_TRUE(big.saturated);
  ASSERT_EQ(big.u.size(), 4);
  for (double u : big.u) EXPECT_EQ(std::abs(u), g.servo_limit_rad) << u;
  // A NaN reaching the layer (the envelope monitor faults the same tick, but
  // the servos are still commanded) becomes trim on the servos it reaches, flagged.
  x.x(reg.signals().state(Role::v)) = std::nan("");
  c.reference << 0.01, 0.0, 0.0, 0.0;
  const ServoCommand nan = reg.step(x, c);
  EXPECT_TRUE(nan.saturated);
  int trimmed = 0;
  for (double u : nan.u) {
    EXPECT_TRUE(std::isfinite(u)) << u;
    trimmed += u == 0;
  }
  EXPECT_GE(trimmed, 1);
}

// The two hold tests' common ground: wedge_4_hold's f1 and its regulation layer, an estimate
// at a fixed position and heading, and a plain vc command (no hold).
struct HoldCase {
  const VehicleGains& g = *testing::loaded_gain_set("wedge_4_hold").vehicle("f1");
  RegulationLayer reg{g};
  StateEstimate x;
  RegulationCommand vc;
  explicit HoldCase(double psi) {
    x.x.setZero(reg.signals().states);
    x.position << 4, -2, 10;
    x.psi = psi;
    vc.mode = RegulationMode::VelocityControl;
    vc.reference << 0.2, -0.1, 0.05, 0;
  }
};

// Position hold (CoordinationParameters::hold_axes): on a held axis the
// regulation layer adds pc's K_p (reference - position) to the velocity
// demand, on any other axis the reference is ignored. Exact: the same sums.
TEST(PositionHold, TheRegulationLayerClosesPcsLoopOnTheHeldAxesOnly) {
  HoldCase h(0.7);
  auto& [g, reg, x, vc] = h;
  ASSERT_EQ(g.coordination.hold_axes, kHoldX | kHoldY | kHoldZ);
  ASSERT_EQ(g.coordination.hold_band_m, 1.9);
  x.x(reg.signals().state(Role::u)) = 0.3;
  RegulationCommand held = vc;
  held.hold_axes = kHoldZ;
  held.hold_reference = x.position + Eigen::Vector3d(3, -5, 1.5);  // x and y not held: ignored
  RegulationCommand expected = vc;
  const double k_w = g.subsystems[0].K_p(0);  // subsystem_1's outputs: V_zb (w), omega_zb (r)
  ASSERT_EQ(g.subsystems[0].outputs[0].role, "w");
  expected.reference(2) += k_w * 1.5;
  EXPECT_EQ(reg.step(x, held).u, reg.step(x, expected).u);
  EXPECT_NE(reg.step(x, held).u, reg.step(x, vc).u);
  held.hold_axes = kHoldX | kHoldY | kHoldZ;
  expected.reference(0) += g.subsystems[1].K_p(0) * 3;
  expected.reference(1) += g.subsystems[1].K_p(1) * -5;
  ASSERT_EQ(g.subsystems[1].outputs[0].role, "u");
  EXPECT_EQ(reg.step(x, held).u, reg.step(x, expected).u);
}

// Heading hold (kHoldHeading): the yaw-rate demand gains pc's K_r times the
// heading error, taken the short way round; the other demands are untouched.
TEST(PositionHold, HeadingHoldAddsPcsHeadingLoopToTheYawRateDemand) {
  HoldCase h(3.0);
  auto& [g, reg, x, vc] = h;
  RegulationCommand held = vc;
  held.hold_axes = kHoldHeading;
  held.hold_reference = x.position + Eigen::Vector3d(3, -5, 1.5);  // no position axis held: ignored
  held.hold_heading = -3.0;  // 2 pi - 6 = 0.283 rad ahead, not 6 rad behind
  const double k_r = g.subsystems[0].K_p(1);
  ASSERT_EQ(g.subsystems[0].outputs[1].role, "r");
  RegulationCommand expected = vc;
  expected.reference(3) += k_r * (2 * M_PI - 6.0);
  const ServoCommand a = reg.step(x, held), b = reg.step(x, expected);
  for (Eigen::Index i = 0; i < a.u.size(); ++i) EXPECT_NEAR(a.u(i), b.u(i), 1e-15) << i;
  EXPECT_NE(reg.step(x, held).u, reg.step(x, vc).u);
}

// The heading reference: the heading at entry (the velocity modes command no
// yaw rate), kept within the band of the heading, across the +-pi seam too.
TEST(PositionHold, TheHeadingReferenceStaysAtEntryWithinTheBand) {
  CoordinationParameters p = testing::loaded_gain_set("wedge_4_hold").vehicle("f1")->coordination;
  p.hold_axes = kHoldZ | kHoldHeading;
  p.hold_heading_band_rad = 0.3;
  CoordinationLayer layer(p);
  StateEstimate x;
  x.position << 1, 2, 10;
  x.psi = 3.1;
  x.time_s = 5;
  layer.enter(CoordinationMode::Vel, x);
  EXPECT_EQ(layer.step(x, 6).hold_heading, 3.1);
  x.psi = -3.1;  // turned 0.083 rad on, across the seam: within the band, the reference stays
  EXPECT_NEAR(wrap_angle(layer.step(x, 7).hold_heading - 3.1), 0, 1e-12);  // an angle: the same heading mod 2 pi
  x.psi = -2.5;  // 0.68 rad on: the reference follows to the band's edge behind the heading
  RegulationCommand c = layer.step(x, 8);
  EXPECT_NEAR(wrap_angle(c.hold_heading - x.psi), -0.3, 1e-12);
  EXPECT_EQ(c.hold_axes, kHoldZ | kHoldHeading);
  x.psi = -2.6;  // back by 0.1: the reference stays where the band left it
  EXPECT_NEAR(wrap_angle(layer.step(x, 9).hold_heading - (-2.8)), 0, 1e-12);
}

// The loop the export certifies and the vehicle's judge recomputes
// (position_hold_loop) is the loop that flies: over 300 random outer-loop
// gains (each K_p entry scaled by 0.2 to 40, log-uniform) and held axes, its
// eigenvalue verdict agrees with the onboard regulation layer flown on the
// designed model (RK4 at 5 ms, heading 0, the held positions integrating the
// body velocities by role, from a 1 m offset): decayed below a tenth where
// the matrix is Hurwitz, grown past ten times where it is not. Gains whose
// verdict is within 0.08 1/s of the axis are left out (too slow to tell in
// 100 s). Nothing of the matrix's construction enters the simulation.
TEST(PositionHold, TheCertifiedLoopIsTheLoopTheRegulationLayerFlies) {
  const VehicleGains& base = *testing::loaded_gain_set("wedge_4_hold").vehicle("f1");
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> log_factor(std::log(0.2), std::log(40.0));
  // Heading with the vertical axis only: the horizontal demands turn with psi (the certified loop takes the heading constant).
  const std::uint8_t masks[] = {kHoldX, kHoldY, kHoldZ, kHoldX | kHoldY, kHoldX | kHoldY | kHoldZ, kHoldHeading, kHoldZ | kHoldHeading};
  int stable = 0, unstable = 0;
  for (int k = 0; k < 300; ++k) {
    VehicleGains g = base;
    const std::uint8_t axes = masks[k % 7];
    g.coordination.hold_axes = axes;
    double verdict = -std::numeric_limits<double>::infinity();  // the largest real part over the held loops
    for (SubsystemGains& s : g.subsystems) {
      for (Eigen::Index l = 0; l < s.K_p.size(); ++l) s.K_p(l) *= std::exp(log_factor(rng));
      const std::vector<Eigen::Index> held = held_outputs(s, axes);
      if (held.empty()) continue;
      const Eigen::MatrixXd M = position_hold_loop(s.A + s.B * s.F, s.B, s.G, s.C, s.K_p, held);
      ASSERT_GT(M.size(), 0);
      verdict = std::max(verdict, Eigen::EigenSolver<Eigen::MatrixXd>(M).eigenvalues().real().maxCoeff());
    }
    if (std::abs(verdict) < 0.08) continue;
    RegulationLayer reg(g);
    const SignalMap& map = reg.signals();
    // The plant: each subsystem's x' = A x + B u on its slice; the held positions p' = V by role.
    const auto derivative = [&](const Eigen::VectorXd& z) {
      StateEstimate e;
      e.x = z.head(map.states);
      e.position = z.segment<3>(map.states);
      e.psi = z(map.states + 3);
      RegulationCommand c;
      c.mode = RegulationMode::VelocityControl;
      c.reference.setZero();
      c.hold_axes = axes;
      c.hold_reference.setZero();
      c.hold_heading = 0;
      const ServoCommand u = reg.step(e, c);
      Eigen::VectorXd dz = Eigen::VectorXd::Zero(z.size());
      for (int b = 0; b < map.subsystems; ++b) {
        const auto& sub = map.subsystem[static_cast<std::size_t>(b)];
        const SubsystemGains& s = g.subsystems[static_cast<std::size_t>(b)];
        dz.segment(sub.state_offset, sub.states) = s.A * z.segment(sub.state_offset, sub.states) + s.B * u.u.segment(sub.input_offset, sub.inputs);
      }
      const Role by_axis[3] = {Role::u, Role::v, Role::w};
      for (int a = 0; a < 3; ++a)
        if (axes & (1u << a)) dz(map.states + a) = z(map.state(by_axis[a]));
      if (axes & kHoldHeading) dz(map.states + 3) = z(map.state(Role::r));  // level: psi' = r
      return dz;
    };
    // With the heading held every offset starts at 0.01 (rad, m): wrap_angle is the identity while
    // |psi| < pi, and a growing loop passes ten times its start well before that.
    const double offset = axes & kHoldHeading ? 0.01 : 1.0;
    Eigen::VectorXd z = Eigen::VectorXd::Zero(map.states + 4);
    for (int a = 0; a < 4; ++a)
      if (axes & (1u << a)) z(map.states + a) = offset;
    const double h = 0.005, start = z.norm();
    for (int i = 0; i < 20000 && z.norm() < 1e6; ++i) {
      const Eigen::VectorXd k1 = derivative(z), k2 = derivative(z + 0.5 * h * k1), k3 = derivative(z + 0.5 * h * k2), k4 = derivative(z + h * k3);
      z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    SCOPED_TRACE("case " + std::to_string(k) + ", axes " + hold_axes_text(axes) + ", largest real part " + std::to_string(verdict));
    if (verdict < 0) {
      ++stable;
      EXPECT_LT(z.norm(), 0.1 * start);
    } else {
      ++unstable;
      EXPECT_GT(z.norm(), 10 * start);
    }
  }
  std::cout << stable << " stable and " << unstable << " unstable gain draws flown\n";
  EXPECT_GT(stable, 40);
  EXPECT_GT(unstable, 20);
}

// The coordination layer's hold reference: the entry position plus the
// integral of the commanded velocity, never more than the band from the
// vehicle; without hold no reference is given.
TEST(PositionHold, TheReferenceIntegratesTheCommandWithinTheBand) {
  CoordinationParameters p = testing::loaded_gain_set("wedge_4_hold").vehicle("f1")->coordination;
  p.hold_band_m = 2;
  p.hold_axes = kHoldX | kHoldZ;
  CoordinationLayer layer(p);
  StateEstimate x;
  x.position << 1, 2, 10;
  x.time_s = 5;
  layer.enter(CoordinationMode::FormationVel, x);
  const Eigen::Vector3d v(1, -0.5, 0.25);
  RegulationCommand c = layer.step(x, 6, v);  // the vehicle stays where it entered
  EXPECT_EQ(c.mode, RegulationMode::VelocityControl);
  EXPECT_EQ(c.hold_axes, kHoldX | kHoldZ);
  EXPECT_EQ(c.reference.head<3>(), v);
  EXPECT_NEAR((c.hold_reference - (x.position + v)).norm(), 0, 1e-15);
  for (double t = 6.5; t <= 20; t += 0.5) c = layer.step(x, t, v);
  EXPECT_NEAR((c.hold_reference - (x.position + Eigen::Vector3d(2, -2, 2))).norm(), 0, 1e-12) << c.hold_reference.transpose();
  x.position.z() = 13;  // the vehicle moves, still within the band: the reference goes on integrating
  EXPECT_NEAR(layer.step(x, 20.5, v).hold_reference.z(), 12.125, 1e-12);
  x.position.z() = 20;  // beyond it: the reference is kept within the band of the vehicle
  EXPECT_NEAR(layer.step(x, 21, v).hold_reference.z(), 18, 1e-12);
  // A 2-D follower's desired height (its leader's plus the offset's) replaces the integral on z, within the band.
  EXPECT_EQ(layer.step(x, 21.5, v, 30.0).hold_reference.z(), 22);
  EXPECT_EQ(layer.step(x, 22, v, 19.25).hold_reference.z(), 19.25);
  EXPECT_NEAR(layer.step(x, 22.5, v).hold_reference.z(), 19.375, 1e-12);  // none given (NaN): the integral goes on from there
  p.hold_axes = 0;
  CoordinationLayer plain(p);
  plain.enter(CoordinationMode::Vel, x);
  EXPECT_EQ(plain.step(x, 30).hold_axes, 0);
}

// The hold drag (CoordinationLayer::hold_drag_m, what an obstacle certificate
// tolerates of the leader): 0 while the band never clamps; otherwise the
// farthest the clamps' summed horizontal displacement has taken the
// reference off the integral, kept as its largest, running on across a mode's
// entry; the vertical clamp is not counted.
TEST(PositionHold, TheDragIsTheFarthestTheBandMovedTheReferenceOffTheIntegral) {
  CoordinationParameters p = testing::loaded_gain_set("wedge_4_hold").vehicle("leader")->coordination;
  p.hold_band_m = 2;
  p.hold_axes = kHoldX | kHoldY | kHoldZ;
  p.velocity_command_m_s = Eigen::Vector3d(1, 0, 0);
  CoordinationLayer layer(p);
  StateEstimate x;
  x.position << 0, 0, 10;
  x.time_s = 0;
  layer.enter(CoordinationMode::Vel, x);
  for (double t = 0.5; t <= 10; t += 0.5) x.position.x() = t, x.time_s = t, layer.step(x, t);  // it flies the command: no clamp
  EXPECT_EQ(layer.hold_drag_m(), 0);
  x.position.z() = 20;  // 10 m up: clamped on z only, not a horizontal drag
  layer.step(x, 10.5);
  EXPECT_EQ(layer.hold_drag_m(), 0);
  x.position << 10.5, 5, 20;  // 5 m east: the reference is dragged 3 m east (to 2 m from the vehicle)
  layer.step(x, 10.5);
  EXPECT_NEAR(layer.hold_drag_m(), 3, 1e-12);
  x.position << 11, 0, 20;  // back: dragged 1 m west, the net 2 m, the largest still 3 m
  x.time_s = 11;
  EXPECT_NEAR(layer.step(x, 11).hold_reference.y(), 2, 1e-12);
  EXPECT_NEAR(layer.hold_drag_m(), 3, 1e-12);
  layer.enter(CoordinationMode::Vel, x);  // a new entry restarts the reference at the estimate, the sum runs on
  x.position << 11, 6, 20;
  layer.step(x, 11);
  EXPECT_NEAR(layer.hold_drag_m(), 6, 1e-12);  // net 2 m + 4 m east
}

// A mission's hold_drag_limit_m (what an obstacle certificate tolerates of its
// leader): a vehicle pushed off its commanded track faster than the band can
// follow raises HoldDrag at the tick after the drag first passes the limit,
// not before, and stops there with its position held; without the limit the
// same flight flies on. Nothing allocated in the tick either way.
TEST(PositionHold, AMissionsDragLimitRaisesHoldDragOnceTheDragPassesIt) {
  const GainSet& g = testing::loaded_gain_set("wedge_4_hold");
  const CoordinationParameters& p = g.vehicle("leader")->coordination;
  ASSERT_EQ(p.hold_axes & (kHoldX | kHoldY), kHoldX | kHoldY);
  const double limit = 3, drift = 0.5;  // m; m/s east, beside the commanded velocity
  for (const bool limited : {true, false}) {
    SCOPED_TRACE(limited ? "limited" : "no limit");
    const Mission m = parse_mission(std::string(R"({"schema":"hfc.mission/1",)") + (limited ? R"("hold_drag_limit_m":3,)" : "") +
                                        R"("tasks":[{"mode":"Vel"}]})",
                                    "m.json")
                          .get();
    EXPECT_EQ(m.hold_drag_limit_m, limited ? limit : 0);
    VehicleStack stack(g, "leader", m, StackOptions{});
    const double dt = 0.02;
    int passed = -1, faulted = -1;
    long allocations = 0;
    double at_fault = 0;
    for (int k = 0; k <= 2000; ++k) {
      const double t = dt * k;
      TickInput in;
      in.t = in.last_ground_message_s = in.estimate.time_s = t;
      in.estimate.x.setZero(stack.signals().states);
      // On the commanded track (the Vel task is entered at tick 0), drifting east.
      in.estimate.position = Eigen::Vector3d(0, 0, 20) + p.velocity_command_m_s * t + Eigen::Vector3d(0, drift * t, 0);
      in.start_mission = k == 0;
      const long before = testing::allocations();
      const TickOutput o = stack.tick(in);
      allocations += testing::allocations() - before;
      if (passed < 0 && o.hold_drag_m > limit) passed = k;
      if (faulted < 0 && o.fault != FaultCause::None) {
        faulted = k, at_fault = o.hold_drag_m;
        EXPECT_EQ(o.fault, FaultCause::HoldDrag);
        EXPECT_EQ(o.coordination, CoordinationMode::Emergency);  // the fault acts at the tick it is raised
        EXPECT_EQ(o.phase, SupervisionLayer::Phase::Emergency);
        EXPECT_EQ(o.regulation.hold_axes, p.hold_axes) << "held where it stopped (emergency_holds_position)";
        EXPECT_TRUE(o.regulation.reference.head<3>().isZero());
      }
    }
    EXPECT_EQ(allocations, 0);
    // The band follows the drift once it is out: the drag passes 3 m about (3 + band) / drift after the start.
    ASSERT_GT(passed, 0);
    EXPECT_NEAR(passed * dt, (limit + p.hold_band_m) / drift, 3 * dt);
    if (limited) {
      EXPECT_EQ(faulted, passed + 1) << "raised at the next tick, not before";
      EXPECT_LE(at_fault - limit, drift * 2 * dt + 1e-12) << "past the limit by at most two ticks' drift";
    } else {
      EXPECT_EQ(faulted, -1);
    }
  }
  // A limit the vehicle's set could never trip (no horizontal position hold) is refused.
  const Mission m = parse_mission(R"({"schema":"hfc.mission/1","hold_drag_limit_m":3,"tasks":[{"mode":"Vel"}]})", "m.json").get();
  try {
    VehicleStack unheld(testing::loaded_gain_set("single_vehicle"), "helion", m, StackOptions{});
    ADD_FAILURE() << "a hold drag limit without a position hold was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hold_drag_limit_m"), std::string::npos) << e.what();
  }
}

// Emergency holds the position where it began only for a lost link, an
// external abort or a dragged hold, and only with a set's position hold (emergency_holds_position);
// otherwise it stops with zero velocity alone, as before.
TEST(PositionHold, EmergencyHoldsItsEntryPositionOnlyForALostLinkAnAbortOrADraggedHold) {
  const CoordinationParameters held = testing::loaded_gain_set("wedge_4_hold").vehicle("f1")->coordination;
  ASSERT_NE(held.hold_axes, 0);
  StateEstimate x;
  x.position << 40, -3, 20;
  x.time_s = 7;
  int holding = 0;
  for (int k = 0; k <= static_cast<int>(kLastFaultCause); ++k) {
    const auto cause = static_cast<FaultCause>(k);
    SCOPED_TRACE(to_string(cause));
    CoordinationLayer layer(held);
    layer.enter(CoordinationMode::Emergency, x, 0, 0, cause);
    StateEstimate moved = x;
    moved.position += Eigen::Vector3d(1, 0.5, -0.25);  // pushed off (a wind), within the band
    const RegulationCommand c = layer.step(moved, 9);
    EXPECT_EQ(c.mode, RegulationMode::VelocityControl);
    EXPECT_TRUE(c.reference.isZero()) << "zero velocity and yaw rate either way";
    const bool holds = cause == FaultCause::GroundLinkLost || cause == FaultCause::LeaderLinkLost || cause == FaultCause::External ||
                       cause == FaultCause::HoldDrag;
    EXPECT_EQ(emergency_holds_position(cause), holds);
    if (holds) {
      ++holding;
      EXPECT_EQ(c.hold_axes, held.hold_axes);
      EXPECT_EQ(c.hold_reference, x.position) << "held where the emergency began";
    } else {
      EXPECT_EQ(c.hold_axes, 0);
    }
    CoordinationParameters plain = held;
    plain.hold_axes = 0;
    CoordinationLayer without(plain);
    without.enter(CoordinationMode::Emergency, x, 0, 0, cause);
    EXPECT_EQ(without.step(moved, 9).hold_axes, 0) << "no hold without the set's position hold";
  }
  EXPECT_EQ(holding, 4);
}

// Property: for random airframes (1 to 4 subsystems, 1 to 5 servos and 1 to
// 14 states each, so both the kernels compiled for a shape and the runtime
// loop run; one trial in five with a shipped airframe's layout, which has a
// kernel of its own; roles scattered over the states), every servo equals
// F_k x_k + G_k d_k computed directly with Eigen, d_k the body-frame demand
// K_p (r - x_out) taken by output role, clipped to the limit. 1e-12 relative:
// the two differ only in the order of the sums.
TEST(RegulationLayer, EveryShapeMatchesTheDirectProductOnRandomAirframes) {
  std::mt19937 rng(20261216);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  const std::array<const char*, 4> output_roles = {"u", "v", "w", "r"};
  const std::array<const char*, 6> needed_states = {"u", "v", "w", "r", "phi", "theta"};
  int fixed_shapes = 0, runtime_shapes = 0;
  for (int trial = 0; trial < 400; ++trial) {
    VehicleGains g;
    g.id = "random";
    g.servo_limit_rad = uniform(0.05, 1.0);
    // Shipped layouts (servos x states per subsystem): the HeLion's, the synthetic model's and the Lynx's.
    const std::vector<std::pair<int, int>> layout = trial % 10 == 0 ? std::vector<std::pair<int, int>>{{2, 3}, {2, 8}}
                                                    : trial % 10 == 5 ? std::vector<std::pair<int, int>>{{4, 8}}
                                                                      : std::vector<std::pair<int, int>>{};
    const int subsystems = layout.empty() ? pick(1, 4) : static_cast<int>(layout.size());
    std::vector<int> owner(4);  // subsystem of each output role; every subsystem owns at least one
    for (int l = 0; l < 4; ++l) owner[static_cast<std::size_t>(l)] = l < subsystems ? l : pick(0, subsystems - 1);
    std::shuffle(owner.begin(), owner.end(), rng);
    int states_left = kMaxStates, inputs_left = kMaxInputs;
    for (int k = 0; k < subsystems; ++k) {
      SubsystemGains s;
      const int n = layout.empty() ? pick(1, std::min(14, states_left - (subsystems - 1 - k))) : layout[static_cast<std::size_t>(k)].second;
      const int m = layout.empty() ? pick(1, std::min(5, inputs_left - (subsystems - 1 - k))) : layout[static_cast<std::size_t>(k)].first;
      states_left -= n, inputs_left -= m;
      for (int j = 0; j < n; ++j) s.states.push_back({"x" + std::to_string(k) + "_" + std::to_string(j), "1", ""});
      for (int i = 0; i < m; ++i) s.inputs.push_back({"u" + std::to_string(k) + "_" + std::to_string(i), "rad", ""});
      for (int l = 0; l < 4; ++l)
        if (owner[static_cast<std::size_t>(l)] == k) s.outputs.push_back({std::string("y_") + output_roles[static_cast<std::size_t>(l)], "1", output_roles[static_cast<std::size_t>(l)]});
      s.F = Eigen::MatrixXd::Random(m, n);
      s.G = Eigen::MatrixXd::Random(m, static_cast<Eigen::Index>(s.outputs.size()));
      s.K_p = Eigen::VectorXd::Random(static_cast<Eigen::Index>(s.outputs.size())).cwiseAbs();
      (m <= 4 && n <= 12 ? fixed_shapes : runtime_shapes)++;
      g.subsystems.push_back(std::move(s));
    }
    // The six roles the stack reads, on distinct random states of the airframe.
    std::vector<std::pair<int, int>> slots;
    for (int k = 0; k < subsystems; ++k)
      for (int j = 0; j < static_cast<int>(g.subsystems[static_cast<std::size_t>(k)].states.size()); ++j) slots.emplace_back(k, j);
    if (slots.size() < needed_states.size()) continue;
    std::shuffle(slots.begin(), slots.end(), rng);
    for (std::size_t r = 0; r < needed_states.size(); ++r)
      g.subsystems[static_cast<std::size_t>(slots[r].first)].states[static_cast<std::size_t>(slots[r].second)].role = needed_states[r];

    RegulationLayer reg(g);
    StateEstimate x;
    x.x = StateVector::Random(reg.signals().states);
    x.position = Eigen::Vector3d::Random() * 20;
    x.psi = uniform(-3.1, 3.1);
    RegulationCommand c;
    c.mode = trial % 2 ? RegulationMode::PositionControl : RegulationMode::VelocityControl;
    c.reference = Eigen::Vector4d::Random() * (c.mode == RegulationMode::PositionControl ? 20.0 : 0.5);
    const ServoCommand got = reg.step(x, c);
    ASSERT_EQ(got.u.size(), reg.signals().inputs);

    Eigen::Vector4d v = c.reference;  // by role: u v w r
    if (c.mode == RegulationMode::PositionControl) {
      std::array<double, 4> k_p{};
      for (const SubsystemGains& s : g.subsystems)
        for (std::size_t l = 0; l < s.outputs.size(); ++l)
          for (std::size_t q = 0; q < 4; ++q)
            if (s.outputs[l].role == output_roles[q]) k_p[q] = s.K_p(static_cast<Eigen::Index>(l));
      v << k_p[0] * (c.reference(0) - x.position(0)), k_p[1] * (c.reference(1) - x.position(1)), k_p[2] * (c.reference(2) - x.position(2)),
          k_p[3] * wrap_angle(c.reference(3) - x.psi);
    }
    const Eigen::Vector4d demand(std::cos(x.psi) * v(0) + std::sin(x.psi) * v(1), -std::sin(x.psi) * v(0) + std::cos(x.psi) * v(1), v(2), v(3));
    bool saturated = false;
    for (int k = 0; k < subsystems; ++k) {
      const SubsystemGains& s = g.subsystems[static_cast<std::size_t>(k)];
      const SignalMap::Subsystem& d = reg.signals().subsystem[static_cast<std::size_t>(k)];
      Eigen::VectorXd y(static_cast<Eigen::Index>(s.outputs.size()));
      for (std::size_t l = 0; l < s.outputs.size(); ++l)
        for (std::size_t q = 0; q < 4; ++q)
          if (s.outputs[l].role == output_roles[q]) y(static_cast<Eigen::Index>(l)) = demand(static_cast<Eigen::Index>(q));
      const Eigen::VectorXd want = s.F * x.x.segment(d.state_offset, d.states) + s.G * y;
      for (int i = 0; i < d.inputs; ++i) {
        const double w = want(i), clipped = std::clamp(w, -g.servo_limit_rad, g.servo_limit_rad);
        saturated |= clipped != w;
        EXPECT_NEAR(got.u(d.input_offset + i), clipped, 1e-12 * std::max(1.0, std::abs(w))) << "trial " << trial << " subsystem " << k << " servo " << i;
      }
    }
    EXPECT_EQ(got.saturated, saturated) << "trial " << trial;
  }
  EXPECT_GT(fixed_shapes, 100);  // both paths were exercised
  EXPECT_GT(runtime_shapes, 50);
}

TEST(MissionFile, ThesisMissionLoadsAndBadTasksAreNamed) {
  const MissionLoad m = load_mission(testing::data_path("missions/chapter3.json"));
  ASSERT_TRUE(m.error.empty()) << m.error;
  ASSERT_TRUE(m) << m.error;
  ASSERT_EQ(m->tasks.size(), 8u);
  EXPECT_EQ(m->tasks[0].mode, CoordinationMode::Ascend);
  EXPECT_EQ(m->tasks[0].height_m, 8);
  EXPECT_EQ(m->tasks[2].duration_s, 60);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {R"({"schema":"hfc.mission/1","tasks":[{"mode":"Loop","duration_s":3}]})", "/tasks/0/mode: unknown task \"Loop\""},
      {R"({"schema":"hfc.mission/1","tasks":[{"mode":"Hover","height_m":3}]})", "height_m only for Ascend/Descend"},
      {R"({"schema":"hfc.mission/1","tasks":[{"mode":"Ascend"}]})", "Ascend/Descend need height_m"},
      {R"({"schema":"hfc.mission/1","tasks":[{"mode":"Hover"},{"mode":"Vel","duration_s":1}]})", "only the last task may run for ever"},
      {R"({"schema":"hfc.mission/1","tasks":[{"mode":"Hover","duration_s":-1}]})", "/tasks/0/duration_s: must be a positive number"},
      {R"({"schema":"hfc.mission/2","tasks":[]})", "/schema"},
      {R"({"schema":"hfc.mission/1","tasks":[{"mode":"Hover","offset_m":[1,2,3]}]})", "only for Formation"},
      {R"({"schema":"hfc.mission/1","tasks":[{"mode":"Vel","duration_s":1,"until":"ring_1"}]})", "/tasks/0/until: only for Formation"},
      {R"({"schema":"hfc.mission/1","tasks":[{"mode":"Formation","until":"ring_2"}]})", "/tasks/0/until: expected \"ring_1\""},
      {R"({"schema":"hfc.mission/1","tasks":[{"mode":"Formation","until":true}]})", "/tasks/0/until: expected \"ring_1\""},
      {R"({"schema":"hfc.mission/1","hold_drag_limit_m":0,"tasks":[{"mode":"Vel"}]})", "/hold_drag_limit_m: must be a positive finite number"},
      {R"({"schema":"hfc.mission/1","hold_drag_limit_m":-2,"tasks":[{"mode":"Vel"}]})", "/hold_drag_limit_m: must be a positive finite number"},
      {R"({"schema":"hfc.mission/1","hold_drag_limit_m":"12","tasks":[{"mode":"Vel"}]})", "/hold_drag_limit_m: must be a positive finite number"},
      {R"({"schema":"hfc.mission/1","hold_drag_limit_m":1e999,"tasks":[{"mode":"Vel"}]})", "number out of range (not finite)"},
      {R"({"schema":"hfc.mission/1","hold_drag_limt_m":3,"tasks":[{"mode":"Vel"}]})", "/hold_drag_limt_m: unknown field"},
  };
  for (const auto& [text, what] : bad) {
    const MissionLoad r = parse_mission(text, "m.json");
    EXPECT_NE(r.error.find(what), std::string::npos) << text << " -> " << r.error;
    EXPECT_EQ(r.error.rfind("m.json: ", 0), 0u);
  }
}

// A Formation task "until ring_1" ends when both its duration has passed and
// the supervisor keeps ring 1, whichever comes last; a plain task ignores ring 1.
TEST(MissionFile, ATaskUntilRing1EndsOnlyWhenItsTimeIsUpAndRing1IsKept) {
  const MissionLoad m = parse_mission(R"({"schema":"hfc.mission/1","tasks":[
      {"mode":"Formation","duration_s":5,"until":"ring_1"},{"mode":"Formation","until":"ring_1"},
      {"mode":"Formation","duration_s":2},{"mode":"Formation"}]})",
                                      "m.json");
  ASSERT_TRUE(m) << m.error;
  EXPECT_TRUE(m->tasks[0].until_ring1);
  EXPECT_FALSE(m->tasks[2].until_ring1);
  SupervisionLayer s(*m);
  MissionTask next;
  s.start_mission();
  ASSERT_TRUE(s.step(0, false, false, next));
  EXPECT_FALSE(s.step(4.9, false, true, next));   // in ring 1, time not up
  EXPECT_FALSE(s.step(7.0, false, false, next));  // time up, not in ring 1: waits
  EXPECT_EQ(s.task(), 0);
  ASSERT_TRUE(s.step(7.1, false, true, next));
  EXPECT_EQ(s.task(), 1);
  EXPECT_FALSE(s.step(7.2, false, false, next));  // no duration: ring 1 alone ends it
  ASSERT_TRUE(s.step(7.3, false, true, next));
  EXPECT_EQ(s.task(), 2);
  EXPECT_FALSE(s.step(8.0, false, true, next));  // a plain task: its time alone
  ASSERT_TRUE(s.step(9.3, false, false, next));
  EXPECT_EQ(s.task(), 3);
}

// The Chapter 3 scenario: its control rate and its StartMission time.
const Scenario& chapter3() {
  static const Scenario sc = testing::scenario("chapter3_mission");
  return sc;
}
double control_period_s() { return 1 / chapter3().control_rate_hz; }

// Flies the Chapter 3 mission tick by tick against the nonlinear SIL helicopter
// (the default plant), calling `each` after every tick.
template <class F>
void fly_mission(double seconds, F each, const char* set = "single_vehicle", const char* id = "helion") {
  const GainSet& g = testing::loaded_gain_set(set);
  static const Mission m = load_mission(testing::data_path("missions/chapter3.json")).get();
  const SilModelLoad model = load_sil_model(testing::data_path("helion/model.json"));
  ASSERT_TRUE(model.error.empty()) << model.error;
  const Scenario& sc = chapter3();
  const double dt = control_period_s();
  SilOptions sil;
  sil.sensor_period_s = dt;
  RigidBodyHelicopter heli(*model, load_rigid_body(testing::data_path("helion/rigid_body.json")).get(), sil);
  VehicleStack stack(g, id, m, StackOptions{});
  const int start_tick = static_cast<int>(std::lround(sc.vehicles.at(0).start_mission_s / dt));
  for (int k = 0; k <= static_cast<int>(seconds / dt); ++k) {
    const double t = dt * k;
    heli.advance_to(t);
    TickInput in;
    in.t = t;
    in.estimate = heli.measurement();
    in.start_mission = k == start_tick;
    in.last_ground_message_s = t;
    each(stack, in, heli, k);
  }
}

// The Chapter 3 mission (its Vel task too), without and with position hold.
TEST(VehicleStack, NoAllocationInTheTickOverAWholeMission) {
  for (const auto& [set, id] : {std::pair{"single_vehicle", "helion"}, std::pair{"wedge_4_hold", "leader"}}) {
    SCOPED_TRACE(set);
    long allocations = 0, ticks = 0, held = 0;
    fly_mission(
        240,
        [&](VehicleStack& s, TickInput& in, SilPlant& heli, int) {
          const long before = testing::allocations();
          const TickOutput o = s.tick(in);
          allocations += testing::allocations() - before;
          ++ticks;
          held += o.regulation.hold_axes != 0;
          heli.command(o.servo);
        },
        set, id);
    EXPECT_EQ(ticks, std::lround(240 / control_period_s()) + 1);  // ticks 0 .. 240 s inclusive
    EXPECT_EQ(allocations, 0);
    EXPECT_EQ(held > 0, std::string(set) == "wedge_4_hold") << held << " ticks held";
  }
}

// Every shipped airframe's stack is sized at load: the tick allocates nothing
// whatever the model's dimensions (the synthetic model: one subsystem, 8 states, 4 inputs).
TEST(VehicleStack, NoAllocationInTheTickForAnotherAirframe) {
  const Scenario sc = testing::scenario("synthetic_line");
  const GainSet& g = testing::loaded_gain_set("synthetic_coupled");
  const SilModelLoad model = load_sil_model(sc.model_file);
  ASSERT_TRUE(model.error.empty()) << model.error;
  SilOptions sil = sc.sil;
  sil.initial_position = sc.vehicles[0].initial_position;
  LinearHelicopter heli(*model, sil);
  VehicleStack stack(g, "synthetic", sc.vehicles[0].mission, StackOptions{});
  EXPECT_EQ(stack.signals().states, 8);
  EXPECT_EQ(stack.signals().inputs, 4);
  const double dt = 1 / sc.control_rate_hz;
  long allocations = 0, moving = 0;
  for (int k = 0; k <= static_cast<int>(sc.duration_s / dt); ++k) {
    const double t = dt * k;
    heli.advance_to(t);
    TickInput in;
    in.t = in.last_ground_message_s = t;
    in.estimate = heli.measurement();
    in.start_mission = k == static_cast<int>(std::lround(sc.vehicles[0].start_mission_s / dt));
    const long before = testing::allocations();
    const TickOutput o = stack.tick(in);
    allocations += testing::allocations() - before;
    moving += o.coordination == CoordinationMode::Vel;
    EXPECT_NE(o.coordination, CoordinationMode::Emergency) << "at " << t << " s: " << to_string(o.fault);
    if (o.coordination == CoordinationMode::Emergency) break;
    heli.command(o.servo);
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(moving, 5000);  // it flew its mission, not a hover at the start
}

// Issue 18: in an eight-follower formation (data/scenarios/ring_8_line.json,
// nine stacks ticking in turn as the in-process executive does), no vehicle's
// tick allocates, over the whole scenario, and every follower flies the
// formation.
TEST(VehicleStack, NoAllocationInAnyTickOfAnEightFollowerFormation) {
  const Scenario sc = testing::scenario("ring_8_line");
  const GainSet& g = testing::loaded_gain_set("ring_8");
  const SilModelLoad model = load_sil_model(sc.model_file);
  ASSERT_TRUE(model.error.empty()) << model.error;
  std::vector<std::unique_ptr<LinearHelicopter>> helis;
  std::deque<VehicleStack> stacks;  // built in place, never moved
  for (std::size_t i = 0; i < sc.vehicles.size(); ++i) {
    helis.push_back(std::make_unique<LinearHelicopter>(*model, vehicle_sil_options(sc, static_cast<int>(i))));
    stacks.emplace_back(g, sc.vehicles[i].id, sc.vehicles[i].mission, StackOptions{});
  }
  ASSERT_EQ(stacks.size(), 9u);
  const double dt = 1 / sc.control_rate_hz;
  long allocations = 0, ticks = 0;
  std::vector<long> in_ring1(stacks.size(), 0);
  LeaderLink leader;
  for (int k = 0; k <= static_cast<int>(sc.duration_s / dt); ++k) {
    const double t = dt * k;
    for (std::size_t i = 0; i < stacks.size(); ++i) {
      helis[i]->advance_to(t);
      TickInput in;
      in.t = in.last_ground_message_s = t;
      in.estimate = helis[i]->measurement();
      in.start_mission = k == static_cast<int>(std::lround(sc.vehicles[i].start_mission_s / dt));
      if (i > 0) in.leader = leader;
      const long before = testing::allocations();
      const TickOutput o = stacks[i].tick(in);
      allocations += testing::allocations() - before;
      ++ticks;
      helis[i]->command(o.servo);
      if (i == 0) leader = {true, in.estimate.time_s, in.estimate.position, ground_velocity(in.estimate, stacks[0].signals())};
      in_ring1[i] += o.formation_active && o.formation.ring == 1;
      ASSERT_NE(o.coordination, CoordinationMode::Emergency) << sc.vehicles[i].id << " at " << t << " s: " << to_string(o.fault);
    }
  }
  EXPECT_EQ(ticks, 9 * (std::lround(sc.duration_s / dt) + 1));
  EXPECT_EQ(allocations, 0);
  for (std::size_t i = 1; i < stacks.size(); ++i) EXPECT_GT(in_ring1[i], 2500) << sc.vehicles[i].id;  // of 4 500 ticks: in formation most of the flight
}

// A reconfiguration step flown on ring 1 (mission "until": "ring_1") waits,
// past its duration, while the follower's estimate is outside ring 1 of its
// slot, and ends in the tick it is in ring 1; a step on time does not wait.
// The estimate is held still so that nothing but its place decides.
TEST(VehicleStack, AStepOnRing1WaitsUntilTheEstimateIsInRing1) {
  const GainSet& g = testing::loaded_gain_set("wedge_4_hold");
  const Eigen::Vector3d leader(0, 0, 20);  // hovering
  const Eigen::Vector3d slot = leader + g.vehicle("f1")->formation->desired_offset_m;
  for (const bool on_ring1 : {true, false}) {
    SCOPED_TRACE(on_ring1 ? "on ring 1" : "on time");
    const Mission m = parse_mission(std::string(R"({"schema":"hfc.mission/1","tasks":[{"mode":"Formation","duration_s":1)") +
                                        (on_ring1 ? R"(,"until":"ring_1")" : "") + R"(},{"mode":"Formation","offset_m":[0,40,0]}]})",
                                    "m.json")
                          .get();
    VehicleStack stack(g, "f1", m, StackOptions{});
    const double dt = 0.02;
    int task1_tick = -1;
    for (int k = 0; k <= 500 && task1_tick < 0; ++k) {
      const double t = dt * k;
      TickInput in;
      in.t = in.last_ground_message_s = t;
      in.estimate.time_s = t;
      in.estimate.x.setZero(stack.signals().states);
      // 10 m beside the slot (ring 3) for the first 4 s, then on it.
      in.estimate.position = slot + (t < 4 ? Eigen::Vector3d(10, 0, 0) : Eigen::Vector3d::Zero());
      in.start_mission = k == 0;
      in.leader = {true, t, leader, Eigen::Vector3d::Zero()};
      const TickOutput o = stack.tick(in);
      ASSERT_NE(o.coordination, CoordinationMode::Emergency) << t << " s: " << to_string(o.fault);
      if (o.task == 1) task1_tick = k;
      if (on_ring1 && o.task == 1) {  // the tick that ends the task located it in ring 1
        EXPECT_EQ(o.formation.ring, 1);
      }
    }
    ASSERT_GE(task1_tick, 0);
    if (on_ring1) {
      EXPECT_NEAR(task1_tick * dt, 4.0, 1e-9);  // in the first tick in ring 1, not before
    } else {
      EXPECT_NEAR(task1_tick * dt, 1.0, 0.05);
    }
  }
}

TEST(VehicleStack, FaultAtAnyMomentReachesEmergencyWithinOneTick) {
  for (const double fault_at : {0.5, 1.0, 5.0, 17.3, 40.0, 95.0, 130.0, 200.0}) {
    int fault_tick = static_cast<int>(std::lround(fault_at / control_period_s())), emergency_tick = -1;
    FaultCause cause = FaultCause::None;
    fly_mission(fault_at + 2, [&](VehicleStack& s, TickInput& in, SilPlant& heli, int k) {
      in.fault = k == fault_tick;
      const TickOutput o = s.tick(in);
      heli.command(o.servo);
      if (o.coordination == CoordinationMode::Emergency && emergency_tick < 0) emergency_tick = k, cause = o.fault;
    });
    EXPECT_EQ(emergency_tick, fault_tick) << "fault at " << fault_at << " s";  // the same tick
    EXPECT_EQ(cause, FaultCause::External);
  }
}

TEST(VehicleStack, SlowerLayersRunAtTheirOwnRatesAndAFaultStillActsWithinOneTick) {
  const GainSet& g = testing::loaded_gain_set("single_vehicle");
  const Mission m = load_mission(testing::data_path("missions/chapter3.json")).get();
  StackOptions o;
  o.supervision_every = 5;    // 10 Hz at a 50 Hz control rate
  o.coordination_every = 5;
  VehicleStack s(g, "helion", m, o);
  TickInput in;
  in.estimate.x.setZero(s.signals().states);
  in.estimate.position.z() = 10;
  int reference_changes = 0, ticks = 0;
  Eigen::Vector4d last = Eigen::Vector4d::Constant(NAN);
  int started_at = -1, emergency_at = -1;
  for (int k = 0; k < 500; ++k) {
    in.t = in.estimate.time_s = in.last_ground_message_s = control_period_s() * k;
    in.estimate.position.z() = 10 + 0.01 * k;  // climbing: the Ascend reference moves every tick it is generated
    in.start_mission = k == 3;                  // between two supervision steps
    in.fault = k == 401;
    const TickOutput out = s.tick(in);
    if (started_at < 0 && out.coordination == CoordinationMode::Ascend) started_at = k;
    if (emergency_at < 0 && out.coordination == CoordinationMode::Emergency) emergency_at = k;
    if (k > 10 && k < 400) {
      ++ticks;
      reference_changes += !(out.regulation.reference.array() == last.array()).all();
    }
    last = out.regulation.reference;
  }
  EXPECT_EQ(started_at, 5);     // StartMission waits for the next supervision step
  EXPECT_EQ(emergency_at, 401); // a Fault does not
  EXPECT_NEAR(reference_changes, ticks / 5, 2);  // the reference generator at a fifth of the control rate
  EXPECT_THROW(VehicleStack(g, "helion", m, StackOptions{{}, {}, 0, 1}), std::invalid_argument);
}

// NaN, +Inf and -Inf in any one state of the estimate, read by the envelope
// or not, raise NonFiniteSensor in that tick.
TEST(VehicleStack, ANonFiniteValueInAnyStateRaisesNonFiniteSensor) {
  const GainSet& g = testing::loaded_gain_set("single_vehicle");
  const Mission m = load_mission(testing::data_path("missions/chapter3.json")).get();
  const double inf = std::numeric_limits<double>::infinity();
  int cases = 0;
  for (double bad : {std::nan(""), inf, -inf}) {
    VehicleStack probe(g, "helion", m, StackOptions{});
    for (int i = 0; i < probe.signals().states; ++i) {
      VehicleStack s(g, "helion", m, StackOptions{});
      TickInput in;
      in.estimate.x.setZero(s.signals().states);
      in.t = in.estimate.time_s = in.last_ground_message_s = 1;
      in.estimate.position.z() = 10;
      in.start_mission = true;
      ASSERT_EQ(s.tick(in).fault, FaultCause::None);
      in.t = in.estimate.time_s = in.last_ground_message_s = 1.02;
      in.estimate.x(i) = bad;
      EXPECT_EQ(s.tick(in).fault, FaultCause::NonFiniteSensor) << "state " << i << " = " << bad;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 33);  // the HeLion's 11 states, three values each
}

TEST(VehicleStack, AStaleOrNonFiniteSensorOrAnEnvelopeBreachRaisesFaultWithItsCause) {
  const GainSet& g = testing::loaded_gain_set("single_vehicle");
  const Mission m = load_mission(testing::data_path("missions/chapter3.json")).get();
  struct Case {
    std::function<void(TickInput&, const SignalMap&)> spoil;
    FaultCause cause;
  };
  auto at = [](TickInput& in, const SignalMap& m, Role r) -> double& { return in.estimate.x(m.state(r)); };
  const std::vector<Case> cases = {
      {[&](TickInput& in, const SignalMap& m) { at(in, m, Role::phi) = std::nan(""); }, FaultCause::NonFiniteSensor},
      {[](TickInput& in, const SignalMap&) { in.estimate.time_s -= 1; }, FaultCause::StaleSensor},
      {[&](TickInput& in, const SignalMap& m) { at(in, m, Role::u) = 3.6; }, FaultCause::Velocity},
      {[&](TickInput& in, const SignalMap& m) { at(in, m, Role::w) = -3.6; }, FaultCause::Velocity},
      {[&](TickInput& in, const SignalMap& m) { at(in, m, Role::theta) = 0.6; }, FaultCause::Angle},
      {[&](TickInput& in, const SignalMap& m) { at(in, m, Role::flap_b) = -0.6; }, FaultCause::Angle},
      {[&](TickInput& in, const SignalMap& m) { at(in, m, Role::r) = 0.3; }, FaultCause::YawRate},
      {[](TickInput& in, const SignalMap&) { in.estimate.position.z() = -0.1; }, FaultCause::Altitude},
      {[](TickInput& in, const SignalMap&) { in.last_ground_message_s = in.t - 10; }, FaultCause::GroundLinkLost},
      // An estimate sized for another model: refused before any state is read.
      {[](TickInput& in, const SignalMap& m) { in.estimate.x.setZero(m.states - 1); }, FaultCause::SensorLayout},
      {[](TickInput& in, const SignalMap&) { in.estimate.x.resize(0); }, FaultCause::SensorLayout},
  };
  for (const Case& c : cases) {
    VehicleStack s(g, "helion", m, StackOptions{});
    TickInput in;
    in.estimate.x.setZero(s.signals().states);
    in.t = 1;
    in.estimate.time_s = 1;
    in.estimate.position.z() = 10;
    in.last_ground_message_s = 1;
    in.start_mission = true;
    EXPECT_EQ(s.tick(in).fault, FaultCause::None);
    in.t = in.estimate.time_s = 1.02;
    in.last_ground_message_s = 1.02;
    c.spoil(in, s.signals());
    const TickOutput o = s.tick(in);
    EXPECT_EQ(o.fault, c.cause) << to_string(c.cause);
    if (c.cause == FaultCause::SensorLayout) {
      EXPECT_TRUE(o.servo.u.isZero()) << "servos at trim: the estimate cannot be read";
      EXPECT_TRUE(o.broadcast_velocity.hasNaN()) << "no velocity is claimed from it (a receiver drops a NaN)";
    }
    EXPECT_EQ(o.coordination, CoordinationMode::Emergency) << to_string(c.cause);
  }
}

// In formation the broadcast starts at the measured velocity and approaches the
// command through a lag of Theorem 9's Delta t; outside formation it is the
// measured velocity.
TEST(BroadcastVelocity, InFormationItIsTheCommandThroughTheLagFromTheMeasuredVelocity) {
  const GainSet& g = testing::loaded_gain_set("column_4_chain");
  const Mission m = load_mission(testing::data_path("missions/follower_formation.json")).get();
  VehicleStack stack(g, "f2", m, StackOptions{});
  const double tau = stack.broadcast_lag_s(), dt = 0.02, a = 1 - std::exp(-dt / tau);
  EXPECT_EQ(tau, g.vehicle("f2")->formation->smoothing_s);  // Theorem 9's Delta t
  ASSERT_GT(tau, 0);
  const Eigen::Vector3d leader(0, 0, 20);
  const Eigen::Vector3d slot = leader + g.vehicle("f2")->formation->desired_offset_m;
  Eigen::Vector3d before = Eigen::Vector3d::Zero();
  bool was_in_formation = false;
  int formation_ticks = 0;
  for (int k = 0; k <= 1500; ++k) {
    const double t = dt * k;
    TickInput in;
    in.t = in.last_ground_message_s = t;
    in.estimate.time_s = t;
    in.estimate.x.setZero(stack.signals().states);
    in.estimate.x(stack.signals().state(Role::u)) = -0.7;  // heading 0: 0.7 m/s south, measured
    in.estimate.position = slot + Eigen::Vector3d(8, 3, 0);
    in.start_mission = k == 0;
    in.leader = {true, t, leader, Eigen::Vector3d(1, 0, 0)};
    if (k == 1500) in.estimate.position.x() = std::nan("");  // the last tick: a non-finite estimate
    const TickOutput o = stack.tick(in);
    if (k == 1500) {  // faulted, and nothing non-finite is sent (the formation flies the leader's velocity that tick)
      EXPECT_EQ(o.fault, FaultCause::NonFiniteSensor);
      EXPECT_TRUE(o.broadcast_velocity.allFinite());
      EXPECT_EQ(o.formation.cell, -1);
      continue;
    }
    const Eigen::Vector3d measured = ground_velocity(in.estimate, stack.signals());
    if (!o.formation_active) {
      EXPECT_EQ(o.broadcast_velocity, measured) << t;
      was_in_formation = false;
      continue;
    }
    if (!was_in_formation) {
      EXPECT_EQ(o.broadcast_velocity, measured) << t;  // continuous with what it sent before
      EXPECT_GT((o.formation.velocity - measured).norm(), 0.5);  // while the command is elsewhere
    } else {  // then each tick a of the way from where it was towards this tick's command
      EXPECT_LT((o.broadcast_velocity - (before + a * (o.formation.velocity - before))).norm(), 1e-12) << t;
    }
    before = o.broadcast_velocity;
    was_in_formation = true;
    ++formation_ticks;
    if (t > 20 * tau + 1) EXPECT_LT((o.broadcast_velocity - o.formation.velocity).norm(), 1e-6) << t;  // the command held: reached
  }
  EXPECT_GT(formation_ticks, 1000);
}

TEST(VehicleStack, AFollowerMissionNeedsAFormationAndAnUnknownVehicleIsNamed) {
  const GainSet& g = testing::loaded_gain_set("single_vehicle");
  const Mission f = load_mission(testing::data_path("missions/follower_formation.json")).get();
  EXPECT_THROW(VehicleStack(g, "helion", f, StackOptions{}), std::invalid_argument);
  try {
    VehicleStack(g, "nobody", f, StackOptions{});
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no vehicle \"nobody\""), std::string::npos);
  }
}

}  // namespace
}  // namespace hfc::flight
