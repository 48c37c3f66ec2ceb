// The nonlinear SIL plant (flight/rigid_body_helicopter.hpp) against what it
// must reproduce: the identified model's (A, B) at hover, the rigid body's
// closed forms (free fall, constant-rate yaw, translation with attitude,
// torque-free rotation), the kinematics (2.3), its servo and delay models, and
// its data file's refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "data_path.hpp"
#include "flight/linear_helicopter.hpp"
#include "flight/rigid_body_helicopter.hpp"

namespace hfc::flight {
namespace {

using Z = RigidBodyDynamics::Z;

SilModel model(const std::string& airframe) { return load_sil_model(testing::data_path(airframe + "/model.json")).get(); }
RigidBody body(const std::string& airframe) { return load_rigid_body(testing::data_path(airframe + "/rigid_body.json")).get(); }

struct Full {
  Eigen::MatrixXd A, B;
};
Full full(const SilModel& m) {
  Full f{Eigen::MatrixXd::Zero(m.map.states, m.map.states), Eigen::MatrixXd::Zero(m.map.states, m.map.inputs)};
  for (int k = 0; k < m.map.subsystems; ++k) {
    const auto& q = m.map.subsystem[static_cast<std::size_t>(k)];
    f.A.block(q.state_offset, q.state_offset, q.states, q.states) = m.subsystems[static_cast<std::size_t>(k)].A;
    f.B.block(q.state_offset, q.input_offset, q.states, q.inputs) = m.subsystems[static_cast<std::size_t>(k)].B;
  }
  return f;
}

// Central differences of model_derivative at (x0, delta0), heading psi0, calm air.
Full jacobian(const RigidBodyDynamics& d, const StateVector& x0, const InputVector& u0, double psi0 = 0.3) {
  const Eigen::Index n = x0.size(), m = u0.size();
  Full J{Eigen::MatrixXd(n, n), Eigen::MatrixXd(n, m)};
  const double h = 1e-6;
  const Eigen::Vector3d calm = Eigen::Vector3d::Zero();
  for (Eigen::Index j = 0; j < n; ++j) {
    StateVector xp = x0, xm = x0;
    xp(j) += h, xm(j) -= h;
    J.A.col(j) = (d.model_derivative(xp, psi0, u0, calm) - d.model_derivative(xm, psi0, u0, calm)) / (2 * h);
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    InputVector up = u0, um = u0;
    up(j) += h, um(j) -= h;
    J.B.col(j) = (d.model_derivative(x0, psi0, up, calm) - d.model_derivative(x0, psi0, um, calm)) / (2 * h);
  }
  return J;
}

// Tolerance of a central difference with h = 1e-6 on entries of size up to ~350:
// truncation h^2 |f'''| ~ 1e-12 |A| and rounding eps |f| / h ~ 1e-10 |A|; 1e-7 relative
// to max(1, |A|) is three orders above both and far below any printed digit (1e-4).
constexpr double kJacobianTol = 1e-7;

TEST(RigidBodyPlant, JacobianAtHoverIsTheIdentifiedModelForEveryShippedAirframe) {
  for (const std::string airframe : {"helion", "synthetic_coupled", "lynx"}) {
    const SilModel m = model(airframe);
    const RigidBodyDynamics d(m, body(airframe));
    const Full ref = full(m);
    const Full J = jacobian(d, StateVector::Zero(m.map.states), InputVector::Zero(m.map.inputs));
    const double scale = std::fmax(1.0, ref.A.cwiseAbs().maxCoeff());
    // The trim is an equilibrium: the rotor's trim force holds the body against gravity
    // (the Lynx's at 3.4 deg pitch and -3.1 deg roll), so nothing moves at rest.
    EXPECT_LE(d.model_derivative(StateVector::Zero(m.map.states), 0.3, InputVector::Zero(m.map.inputs), Eigen::Vector3d::Zero())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12 * scale)
        << airframe;
    EXPECT_LE((J.A - ref.A).cwiseAbs().maxCoeff(), kJacobianTol * scale) << airframe << "\n" << (J.A - ref.A);
    EXPECT_LE((J.B - ref.B).cwiseAbs().maxCoeff(), kJacobianTol * scale) << airframe << "\n" << (J.B - ref.B);
  }
}

TEST(RigidBodyPlant, DeclaredCrossCouplingIsBoundedBetweenSubsystemsOnlyAndShowsInTheJacobian) {
  const SilModel m = model("helion");
  const Full ref = full(m);
  const double bound = 0.05;
  const RigidBodyDynamics d(m, body("helion"), bound, 7), same(m, body("helion"), bound, 7), other(m, body("helion"), bound, 8);
  const Eigen::MatrixXd& D = d.cross_coupling();
  EXPECT_TRUE(D.isApprox(same.cross_coupling()));        // reproducible per seed
  EXPECT_FALSE(D.isApprox(other.cross_coupling()));      // and the seed matters
  const auto& s1 = m.map.subsystem[0];
  for (int i = 0; i < m.map.states; ++i)
    for (int j = 0; j < m.map.states; ++j) {
      const bool same_subsystem = (i < s1.states) == (j < s1.states);
      if (same_subsystem) {
        EXPECT_EQ(D(i, j), 0) << i << "," << j;
      } else {
        EXPECT_LE(std::abs(D(i, j)), bound * ref.A.row(i).cwiseAbs().maxCoeff()) << i << "," << j;
      }
    }
  EXPECT_EQ(D.row(m.map.state(Role::phi)).cwiseAbs().maxCoeff(), 0);  // the kinematics stay exact
  EXPECT_GT(D.cwiseAbs().maxCoeff(), 0.1 * bound);  // something was drawn
  const Full J = jacobian(d, StateVector::Zero(m.map.states), InputVector::Zero(m.map.inputs));
  EXPECT_LE((J.A - ref.A - D).cwiseAbs().maxCoeff(), kJacobianTol * std::fmax(1.0, ref.A.cwiseAbs().maxCoeff()));
  EXPECT_EQ(RigidBodyDynamics(m, body("helion")).cross_coupling().cwiseAbs().maxCoeff(), 0);  // none unless declared
}

// A trimmed forward flight at U0 (Gauss-Newton on every state but u and every input, least norm).
struct Trim {
  StateVector x;
  InputVector u;
  double residual;
};
Trim trim_forward(const RigidBodyDynamics& d, const SilModel& m, double U0) {
  const int n = m.map.states, nu = m.map.inputs, iu = m.map.state(Role::u);
  Trim t{StateVector::Zero(n), InputVector::Zero(nu), 0};
  t.x(iu) = U0;
  const Eigen::Vector3d calm = Eigen::Vector3d::Zero();
  for (int it = 0; it < 50; ++it) {
    const StateVector f = d.model_derivative(t.x, 0, t.u, calm);
    t.residual = f.norm();
    if (t.residual < 1e-12) break;
    const Full J = jacobian(d, t.x, t.u, 0);
    Eigen::MatrixXd Jr(n, n - 1 + nu);
    for (int j = 0, c = 0; j < n; ++j)
      if (j != iu) Jr.col(c++) = J.A.col(j);
    Jr.rightCols(nu) = J.B;
    const Eigen::VectorXd step = Jr.completeOrthogonalDecomposition().solve(-Eigen::VectorXd(f));
    for (int j = 0, c = 0; j < n; ++j)
      if (j != iu) t.x(j) += step(c++);
    t.u += step.tail(nu);
  }
  return t;
}

TEST(RigidBodyPlant, AtATrimmedForwardFlightTheJacobianDiffersByTheRigidBodyTerms) {
  const SilModel m = model("helion");
  const RigidBodyDynamics d(m, body("helion"));
  const double U0 = 3.0;  // m/s, inside the 3.5 m/s envelope
  const Trim t = trim_forward(d, m, U0);
  ASSERT_LT(t.residual, 1e-9) << "no trim found";
  const Full ref = full(m), J = jacobian(d, t.x, t.u, 0);
  const Eigen::MatrixXd diff = J.A - ref.A;
  const int iw = m.map.state(Role::w), iq = m.map.state(Role::q), iv = m.map.state(Role::v), ir = m.map.state(Role::r);
  // Closed forms of omega x V (2.1) at V_x = U0: w'(up) = ... - q u, v' = ... - r u.
  EXPECT_NEAR(diff(iw, iq), -U0, 1e-6);
  EXPECT_NEAR(diff(iv, ir), -U0, 1e-6);
  // The two subsystems are coupled there: heave and yaw (subsystem 1) respond to pitch rate.
  EXPECT_GT(diff.norm(), U0 * std::sqrt(2.0) - 1e-6);
  std::cout << "forward flight at " << U0 << " m/s: trim pitch " << t.x(m.map.state(Role::theta)) << " rad, |J - A|_F = " << diff.norm()
            << ", largest entry " << diff.cwiseAbs().maxCoeff() << "\n";
}

// A minimal airframe for the closed forms: the eight rigid-body states, no
// aerodynamics (only the kinematic and gravity entries that the rigid body
// supplies itself, so f = 0), one collective input strong enough to cut the
// thrust to zero.
SilModel bare_airframe(double g, double collective_gain) {
  SilModel m;
  const std::vector<NamedUnit> states{{"u", "m/s", "u"},     {"v", "m/s", "v"},     {"w", "m/s", "w"},   {"p", "rad/s", "p"},
                                      {"q", "rad/s", "q"},   {"r", "rad/s", "r"},   {"phi", "rad", "phi"}, {"theta", "rad", "theta"}};
  const std::vector<NamedUnit> inputs{{"delta_col", "rad", ""}}, outputs{{"u", "m/s", "u"}, {"v", "m/s", "v"}, {"w", "m/s", "w"}, {"r", "rad/s", "r"}};
  m.map = make_signal_map({{&states, &inputs, &outputs, nullptr}}, "bare");
  SilModel::Subsystem k{Eigen::MatrixXd::Zero(8, 8), Eigen::MatrixXd::Zero(8, 1), Eigen::MatrixXd::Zero(8, 0)};
  k.A(0, 7) = -g, k.A(1, 6) = g, k.A(6, 3) = 1, k.A(7, 4) = 1;
  k.B(2, 0) = collective_gain;
  m.subsystems.push_back(k);
  m.servo_limit_rad = 0.5;
  return m;
}
RigidBody bare_body(double g, const Eigen::Vector3d& J) {
  RigidBody b;
  b.gravity_m_s2 = g;
  b.mass_kg = 2;
  b.inertia_kg_m2 = J.asDiagonal();
  b.rotor_thrust_max_n = 3 * b.mass_kg * g;
  return b;
}

// RK4 of the plant's equations alone (the test's own integrator).
Z integrate(const RigidBodyDynamics& d, Z z, const InputVector& u, double T, double h) {
  const Eigen::Vector3d calm = Eigen::Vector3d::Zero();
  Z k1, k2, k3, k4;
  for (int i = 0; i < static_cast<int>(std::lround(T / h)); ++i) {
    d.derivative(z, u, calm, k1);
    d.derivative(z + 0.5 * h * k1, u, calm, k2);
    d.derivative(z + 0.5 * h * k2, u, calm, k3);
    d.derivative(z + h * k3, u, calm, k4);
    z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return z;
}

Eigen::Matrix3d body_to_ned(const Z& z, int n) { return Eigen::Quaterniond(z(n), z(n + 1), z(n + 2), z(n + 3)).normalized().toRotationMatrix(); }

// The bare airframe's plant (gravity g, collective gain, principal inertia J),
// the closed-form tests' common set-up.
struct BarePlant {
  SilModel model;
  RigidBody body;
  RigidBodyDynamics d;
  BarePlant(double g, double collective_gain, const Eigen::Vector3d& J)
      : model(bare_airframe(g, collective_gain)), body(bare_body(g, J)), d(model, body) {}
  /// All eight states zero, at the origin, heading north: the tests set what they need.
  static StateEstimate rest() {
    StateEstimate s;
    s.x = StateVector::Zero(8);
    return s;
  }
  /// The collective servo already at -0.5 rad in z, and that command: f_w = -0.5 * gain < -g cuts the thrust to zero.
  static InputVector cut_thrust(Z& z) {
    z(8 + 7) = -0.5;
    return InputVector::Constant(1, -0.5);
  }
  /// z integrated for T s (step h) under u, in the model's coordinates.
  StateEstimate after(const Z& z, const InputVector& u, double T, double h = 1e-3) const {
    StateEstimate out;
    d.observe(integrate(d, z, u, T, h), out);
    return out;
  }
};

TEST(RigidBodyPlant, TumblingFreeFallKeepsEnergyAndAngularMomentumAndFallsAsAStone) {
  const double g = 9.81;
  const BarePlant plant(g, 100, {0.2, 0.5, 0.4});
  const RigidBodyDynamics& d = plant.d;
  StateEstimate s = BarePlant::rest();
  s.x(3) = 1.0, s.x(4) = 0.3, s.x(5) = -2.0;  // p, q, r: an asymmetric body tumbling
  s.x(6) = 0.2, s.x(7) = -0.1, s.psi = 0.7;
  s.position = Eigen::Vector3d(5, -3, 100);
  Z z = d.initial(s);
  const InputVector cut = BarePlant::cut_thrust(z);
  const Eigen::Vector3d w0 = s.x.segment<3>(3);
  const Eigen::Matrix3d J = plant.body.inertia_kg_m2;
  const double T = 3, E0 = 0.5 * w0.dot(J * w0);
  const Eigen::Vector3d H0 = body_to_ned(z, 8) * J * w0;
  const Z zt = integrate(d, z, cut, T, 1e-3);  // kept: the angular momentum needs the attitude
  StateEstimate out;
  d.observe(zt, out);
  EXPECT_NEAR(out.position(0), 5, 1e-9);
  EXPECT_NEAR(out.position(1), -3, 1e-9);
  EXPECT_NEAR(out.position(2), 100 - 0.5 * g * T * T, 1e-8);  // z = z0 - g t^2 / 2 whatever the attitude
  const Eigen::Vector3d wt = out.x.segment<3>(3);
  EXPECT_NEAR(0.5 * wt.dot(J * wt), E0, 1e-9 * E0);                  // torque-free: rotational energy kept
  EXPECT_LE((body_to_ned(zt, 8) * J * wt - H0).norm(), 1e-9 * H0.norm());  // and the inertial angular momentum
  EXPECT_GT((wt - w0).norm(), 0.1);  // the rates did change (the test is not vacuous: -J^-1 w x Jw acts)
  // The ground velocity is (0, 0, -g t): the body velocity is that, rotated into the body.
  const Eigen::Vector3d v_ned = body_to_ned(zt, 8) * Eigen::Vector3d(out.x(0), out.x(1), -out.x(2));
  EXPECT_LE((v_ned - Eigen::Vector3d(0, 0, g * T)).norm(), 1e-8);
}

TEST(RigidBodyPlant, ConstantRateYawTurnsTheHeadingAtThatRateAndNothingElse) {
  const BarePlant plant(9.78, 10, {0.2, 0.5, 0.4});
  StateEstimate s = BarePlant::rest();
  s.x(5) = 0.4;  // r
  s.psi = -0.2;
  s.position = Eigen::Vector3d(1, 2, 10);
  const StateEstimate out = plant.after(plant.d.initial(s), InputVector::Zero(1), 5);
  EXPECT_NEAR(out.psi, -0.2 + 0.4 * 5, 1e-9);  // psi' = r: 2 rad in 5 s, inside (-pi, pi]
  EXPECT_NEAR(out.x(6), 0, 1e-12);
  EXPECT_NEAR(out.x(7), 0, 1e-12);
  EXPECT_NEAR(out.x(5), 0.4, 1e-12);  // a principal axis: the rate stays
  EXPECT_LE((out.position - s.position).norm(), 1e-10);  // thrust g balances gravity: it stays put
}

TEST(RigidBodyPlant, TranslationWithAttitudeFollowsTheRotatedKinematics) {
  // omega = 0, thrust cut: V_b' = B_b g (constant), P' = B_b' V_b, so
  // P(t) = P0 + R V_b0 t + g t^2 / 2 (down) in any fixed attitude.
  const double g = 9.81;
  const BarePlant plant(g, 100, {0.2, 0.5, 0.4});
  StateEstimate s = BarePlant::rest();
  s.x(0) = 2.0, s.x(1) = -1.0, s.x(2) = 0.5;  // u, v, w (up)
  s.x(6) = 0.3, s.x(7) = -0.4, s.psi = 2.0;
  s.position = Eigen::Vector3d(0, 0, 50);
  Z z = plant.d.initial(s);
  const InputVector cut = BarePlant::cut_thrust(z);
  const Eigen::Matrix3d R = body_to_ned(z, 8);
  const double T = 2;
  const StateEstimate out = plant.after(z, cut, T);
  const Eigen::Vector3d p_ned = Eigen::Vector3d(0, 0, -50) + R * Eigen::Vector3d(2, -1, -0.5) * T + Eigen::Vector3d(0, 0, 0.5 * g * T * T);
  EXPECT_LE((out.position - Eigen::Vector3d(p_ned(0), p_ned(1), -p_ned(2))).norm(), 1e-9);
  EXPECT_NEAR(out.x(6), 0.3, 1e-12);  // the attitude did not move
  EXPECT_NEAR(out.x(7), -0.4, 1e-12);
  EXPECT_NEAR(out.psi, 2.0, 1e-12);
}

TEST(RigidBodyPlant, TheQuaternionAttitudeAgreesWithEulerAnglesIntegratedBy2_3) {
  // An isotropic body keeps its body rates (no gyroscopic torque): integrate
  // (2.3) for the Euler angles with the same constant rates and compare.
  const BarePlant plant(9.81, 10, {0.3, 0.3, 0.3});
  const Eigen::Vector3d w(0.3, -0.2, 0.5);
  StateEstimate s = BarePlant::rest();
  s.x.segment<3>(3) = w;
  s.x(6) = 0.1, s.x(7) = 0.2, s.psi = -1.0;
  const double T = 4, h = 1e-3;
  const StateEstimate out = plant.after(plant.d.initial(s), InputVector::Zero(1), T, h);
  auto rates = [&](const Eigen::Vector3d& e) {  // eq. (2.3)
    const double ph = e(0), th = e(1);
    return Eigen::Vector3d(w(0) + std::tan(th) * (w(1) * std::sin(ph) + w(2) * std::cos(ph)), w(1) * std::cos(ph) - w(2) * std::sin(ph),
                           (w(1) * std::sin(ph) + w(2) * std::cos(ph)) / std::cos(th));
  };
  Eigen::Vector3d e(0.1, 0.2, -1.0);
  for (int i = 0; i < static_cast<int>(T / h); ++i) {
    const Eigen::Vector3d k1 = rates(e), k2 = rates(e + 0.5 * h * k1), k3 = rates(e + 0.5 * h * k2), k4 = rates(e + h * k3);
    e += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_NEAR(out.x(6), e(0), 1e-9);
  EXPECT_NEAR(out.x(7), e(1), 1e-9);
  EXPECT_NEAR(out.psi, std::remainder(e(2), 2 * M_PI), 1e-9);
  EXPECT_GT(std::abs(e(1) - 0.2), 0.2);  // the attitude moved well away from the start
}

TEST(RigidBodyPlant, TheQuaternionPassesThroughPitch90DegreesWhereEulerAnglesAreSingular) {
  const BarePlant plant(9.81, 10, {0.3, 0.3, 0.3});
  StateEstimate s = BarePlant::rest();
  s.x(4) = 1.0;  // q = 1 rad/s: pitch through 90 deg at t = pi/2 and on to 180 deg
  const Z zt = integrate(plant.d, plant.d.initial(s), InputVector::Zero(1), M_PI, M_PI / 3000);
  // Pitched through 180 deg: upside down, heading reversed.
  const Eigen::Matrix3d R = body_to_ned(zt, 8);
  EXPECT_LE((R - Eigen::Vector3d(-1, 1, -1).asDiagonal().toDenseMatrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(zt.segment<4>(8).norm(), 1.0, 1e-9);
}

TEST(RigidBodyPlant, HoverAtTrimStaysPutAndServosFollowWithLagAndRateLimit) {
  const SilModel m = model("helion");
  const RigidBody b = body("helion");
  SilOptions o;
  o.gps_sigma_m = 0, o.velocity_noise_m_s = 0, o.rate_noise_rad_s = 0, o.angle_noise_rad = 0;
  RigidBodyHelicopter heli(m, b, o);
  heli.advance_to(10);
  EXPECT_LE(heli.truth().x.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((heli.truth().position - o.initial_position).norm(), 1e-12);
  // A collective step of 0.2 rad: the servo slews at 5 rad/s for 40 ms at most,
  // then lags; its effect on the heave rate shows the servo's position.
  ServoCommand c;
  c.u = InputVector::Zero(m.map.inputs);
  const int col = 0;  // delta_col is the first input of subsystem 1
  c.u(col) = 0.2;
  heli.command(c);
  const double w0 = heli.truth().x(m.map.state(Role::w));
  heli.advance_to(10.02);  // the next sensor sample
  const double dw = heli.truth().x(m.map.state(Role::w)) - w0;
  // Ideal servo: w' = 15.6491 * 0.2 = 3.13 m/s^2 at once, 0.0626 m/s after 20 ms.
  // Rate-limited: the lag asks (0.2 - delta) / 0.02 s > 5 rad/s while delta < 0.1,
  // so delta = 5 t throughout and w = 15.6491 * 5 t^2 / 2 = 0.01565 m/s (less the
  // heave damping's -0.68 w, under 1 %).
  EXPECT_LE(dw, 0.01565 + 1e-6);
  EXPECT_GE(dw, 0.01565 * 0.99);
}

TEST(RigidBodyPlant, CommandAndSensorDelaysShiftTheResponseByExactlyTheDelay) {
  const SilModel m = model("helion");
  SilOptions o;
  o.gps_sigma_m = 0, o.velocity_noise_m_s = 0, o.rate_noise_rad_s = 0, o.angle_noise_rad = 0;
  SilOptions delayed = o;
  delayed.command_delay_s = 0.04;
  delayed.sensor_delay_s = 0.06;
  LinearHelicopter now(m, o), late(m, delayed);
  ServoCommand c;
  c.u = InputVector::Zero(m.map.inputs);
  c.u(2) = 0.1;  // delta_roll
  now.command(c);
  late.command(c);
  std::vector<double> truth_now;
  for (int k = 1; k <= 100; ++k) {
    now.advance_to(0.02 * k);
    late.advance_to(0.02 * k);
    truth_now.push_back(now.truth().x(m.map.state(Role::v)));
    // The delayed plant's measurement at t: its truth at t - 0.06, which is the
    // undelayed truth at t - 0.06 - 0.04.
    if (k > 5) {
      EXPECT_NEAR(late.measurement().time_s, now.time() - 0.06, 1e-9) << k;
      if (k >= 6 + 5) {
        EXPECT_NEAR(late.measurement().x(m.map.state(Role::v)), truth_now[static_cast<std::size_t>(k - 1 - 5)], 1e-12) << k;
      }
    }
  }
  EXPECT_GT(std::abs(truth_now.back()), 1e-3);  // something moved
}

TEST(RigidBodyPlant, RefusesModelsWhoseKinematicsItCannotIntegrate) {
  SilModel m = bare_airframe(9.81, 10);
  m.subsystems[0].A(6, 3) = 0.9;  // phi' = 0.9 p: not the kinematics (2.3)
  try {
    RigidBodyDynamics d(m, bare_body(9.81, {0.2, 0.5, 0.4}));
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("phi row"), std::string::npos) << e.what();
  }
}

// The published Westland Lynx (data/lynx) is linearised at a trim attitude of 3.4 deg
// pitch and -3.1 deg roll, which its model file declares, so its phi' row carries q and
// r terms. The trim is the model's: any rigid body flies it (here the synthetic
// airframe's), and the same model read as level is refused, naming the row.
TEST(RigidBodyPlant, TakesTheTrimFromTheModelAndRefusesKinematicRowsNotAtIt) {
  EXPECT_NO_THROW(RigidBodyDynamics(model("lynx"), body("synthetic_coupled")));
  SilModel level = model("lynx");
  ASSERT_NE(level.trim_theta_rad, 0);
  level.trim_phi_rad = level.trim_theta_rad = 0;
  try {
    RigidBodyDynamics d(level, body("lynx"));
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("phi row must be the hover kinematics phi' = p at the model's trim attitude"), std::string::npos)
        << e.what();
  }
}

std::string helion_text() {
  std::ifstream f(testing::data_path("helion/rigid_body.json"));
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(RigidBodyData, RefusesWhatNoRigidBodyHasNamingTheField) {
  const std::string good = helion_text();
  ASSERT_TRUE(parse_rigid_body(good, "rb.json")) << parse_rigid_body(good, "rb.json").error;
  auto edit = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  const std::pair<std::string, std::string> cases[] = {
      {edit("\"mass_kg\": 11.0", "\"mass_kg\": -1"), "/mass_kg"},
      {edit("\"mass_kg\": 11.0", "\"mas_kg\": 11.0"), "/mas_kg: unknown field"},
      {edit("\"gravity_m_s2\": 9.7807", "\"gravity_m_s2\": 0"), "/gravity_m_s2"},
      {edit("[0.0, 0.47667, 0.0]", "[0.1, 0.47667, 0.0]"), "symmetric"},
      {edit("[0.0, 0.0, 0.36309]", "[0.0, 0.0, 0.9]"), "triangle inequality"},
      {edit("[[0.17976, 0.0, 0.0]", "[[-0.17976, 0.0, 0.0]"), "positive definite"},
      {edit("\"rotor_thrust_max_n\": 172.14", "\"rotor_thrust_max_n\": 100"), "/rotor_thrust_max_n"},
      {edit("\"time_constant_s\": 0.02", "\"time_constant_s\": 0"), "/servo/rate_limit_rad_s"},
      {edit("\"hfc.rigid_body/1\"", "\"hfc.rigid_body/2\""), "/schema"},
      // The trim is the model's (its trim_attitude_rad): here it is refused by name, not as an unknown field.
      {edit("\"mass_kg\": 11.0", "\"trim_attitude_rad\": {\"phi\": 0, \"theta\": 0}, \"mass_kg\": 11.0"),
       "/trim_attitude_rad: the trim attitude is the model's, not the rigid body's"},
  };
  for (const auto& [text, field] : cases) {
    const RigidBodyLoad r = parse_rigid_body(text, "rb.json");
    EXPECT_FALSE(r) << field;
    EXPECT_NE(r.error.find(field), std::string::npos) << r.error;
    EXPECT_EQ(r.error.rfind("rb.json: ", 0), 0u) << r.error;
  }
}

}  // namespace
}  // namespace hfc::flight
