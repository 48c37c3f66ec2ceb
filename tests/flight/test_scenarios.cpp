// Scenarios flown against the SIL helicopters (data/scenarios): the Chapter 3
// mission, the Section 5.4 flight tests, the collision scenarios of Sections
// 4.5 and 4.6.4, the link-loss policy, and bit-identical logs for the same seed.
// Every shipped scenario flies against both plants, the linear design model and
// the nonlinear rigid body, with the same acceptance (where the nonlinear plant
// shows what the linear one hides, the test measures it and says why).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/read_file.hpp"

#include "flight/linear_helicopter.hpp"
#include "flight/airframe.hpp"
#include "flight/telemetry_log.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

const VehicleRunSummary& vehicle(const RunSummary& s, const std::string& id) {
  for (const auto& v : s.vehicles)
    if (v.id == id) return v;
  throw std::out_of_range(id);
}

// The horizontal outer-loop gain the set flies (K_p2's first entry), not a typed-in 0.3.
double horizontal_k_p(const GainSet& g, const std::string& id) { return g.vehicle(id)->subsystems[1].K_p(0); }

// 4 sigma of the GPS drift the P outer loop cannot follow: a Gauss-Markov
// error (own and common parts, correlation tau) high-passed by the loop has
// sigma / sqrt(1 + k_p tau).
double gps_allowance(const Scenario& s, double k_p) {
  const double sigma = std::hypot(s.sil.gps_sigma_m, s.gps_common_sigma_m);
  return 4 * sigma / std::sqrt(1 + k_p * s.sil.gps_correlation_s);
}

constexpr PlantKind kPlants[] = {PlantKind::Linear, PlantKind::Nonlinear};
Scenario on(Scenario s, PlantKind k) {
  s.plant = k;
  return s;
}
std::string dir(const std::string& name, PlantKind k) { return testing::run_dir(name + "_" + to_string(k)); }

double tracking(const VehicleRunSummary& v, const std::string& mode) {
  for (const auto& [m, e] : v.worst_tracking_error_m)
    if (m == mode) return e;
  return -1;
}

TEST(Chapter3Mission, FliesItsModesInOrderWithTheirDurationsWithinTheEnvelope) {
  for (const PlantKind plant : kPlants) {
    SCOPED_TRACE(to_string(plant));
    const Scenario s = on(testing::scenario("chapter3_mission"), plant);
    const RunSummary r = run_scenario(s, testing::loaded_gain_set("single_vehicle"), dir("chapter3", plant));
    EXPECT_EQ(r.plant, plant);
    const VehicleRunSummary& v = vehicle(r, "helion");
    std::vector<CoordinationMode> modes;
    for (const auto& [t, m] : v.mode_timeline) modes.push_back(m);
    using enum CoordinationMode;
    ASSERT_EQ(modes, (std::vector<CoordinationMode>{Start, Ascend, Hover, PathZ, Vel, PathC, Hover, Descend, Hover}));
    auto lasted = [&](std::size_t k) { return v.mode_timeline[k + 1].first - v.mode_timeline[k].first; };
    const double tick = 1 / s.control_rate_hz;
    EXPECT_NEAR(lasted(2), 15, tick);
    EXPECT_NEAR(lasted(3), 60, tick);
    EXPECT_NEAR(lasted(4), 35, tick);
    EXPECT_NEAR(lasted(5), 42, tick);
    EXPECT_NEAR(lasted(6), 20, tick);
    // 8 m at 0.5 m/s is 16 s of ramp; the height is reached (0.3 m) within 3 s more.
    EXPECT_GE(lasted(1), 16);
    EXPECT_LE(lasted(1), 19);
    EXPECT_GE(lasted(7), 16);
    EXPECT_LE(lasted(7), 19);
    EXPECT_EQ(v.invariant_violation_ticks, 0);
    EXPECT_EQ(v.saturated_ticks, 0);  // the clipped peak cannot exceed the limit; whether the limit was hit can
    EXPECT_EQ(v.fault_time_s, -1);
    // Tracking (reference against the estimate the loop sees). The P outer loop of
    // Section 3.2.2 is a type-1 loop: a reference moving at v is followed v / k_p
    // behind (k_p = 0.3 1/s horizontally): 3.3 m on the 1 m/s zigzag, at most 5 m
    // on the 1.5 m/s circle. GPS error adds what the loop cannot follow of a
    // Gauss-Markov drift (sigma 3 m, correlation tau 60 s): the high-passed drift
    // has sigma / sqrt(1 + k_p tau) = 0.69 m, and 4 sigma of it is 2.75 m.
    const double k_p = horizontal_k_p(testing::loaded_gain_set("single_vehicle"), "helion");
    const double gps = gps_allowance(s, k_p);
    EXPECT_LE(tracking(v, "PathZ"), 1.0 / k_p + gps);
    EXPECT_LE(tracking(v, "PathC"), 1.5 / k_p + gps);
    EXPECT_LE(tracking(v, "Hover"), 1.5 / k_p * std::exp(-k_p * 5) + gps);  // measured from 5 s after entry
  }
}

TEST(Chapter3Mission, WithExactSensingTheTrackingErrorIsTheOuterLoopLagAlone) {
  for (const PlantKind plant : kPlants) {
    SCOPED_TRACE(to_string(plant));
    Scenario s = on(testing::scenario("chapter3_mission"), plant);
    s.sil.gps_sigma_m = s.gps_common_sigma_m = 0;
    s.sil.velocity_noise_m_s = s.sil.rate_noise_rad_s = s.sil.angle_noise_rad = 0;
    const RunSummary r = run_scenario(s, testing::loaded_gain_set("single_vehicle"), dir("chapter3_exact", plant));
    const VehicleRunSummary& v = vehicle(r, "helion");
    const double k_p = horizontal_k_p(testing::loaded_gain_set("single_vehicle"), "helion");
    EXPECT_LE(tracking(v, "PathZ"), 1.0 / k_p + 0.1);  // 0.1 m: the corners and the inner loop's own lag
    EXPECT_GE(tracking(v, "PathZ"), 1.0 / k_p - 0.1);
    const double omega = 1.5 / 10;  // on the circle the lag is v / sqrt(omega^2 + k_p^2) once settled, v / k_p at most
    EXPECT_LE(tracking(v, "PathC"), 1.5 / k_p);
    EXPECT_GE(tracking(v, "PathC"), 1.5 / std::sqrt(omega * omega + k_p * k_p) - 0.1);
    EXPECT_LE(tracking(v, "Hover"), 1.5 / k_p * std::exp(-k_p * 5));
  }
}

TEST(Chapter2, HoverThroughAWindStepAndTurbulenceAndTheTwentyMetreCircle) {
  const GainSet& g = testing::loaded_gain_set("single_vehicle");
  const double k_p = horizontal_k_p(g, "helion");
  const double gps = gps_allowance(testing::scenario("chapter2_hover"), k_p);
  for (const PlantKind plant : kPlants) {
    SCOPED_TRACE(to_string(plant));
    {
      const RunSummary r = run_scenario(on(testing::scenario("chapter2_hover"), plant), g, dir("hover", plant));
      const VehicleRunSummary& v = vehicle(r, "helion");
      EXPECT_EQ(v.fault, FaultCause::None) << to_string(v.fault);
      EXPECT_EQ(v.fault_time_s, -1);
      EXPECT_EQ(v.invariant_violation_ticks, 0);
      EXPECT_EQ(v.saturated_ticks, 0);
      // Without integral action a steady wind leaves a steady position offset: at rest
      // C x = 0 and x = -(A + B F)^-1 (B G K_p e + E w), and since G = -(C (A + B F)^-1 B)^-1,
      // e = K_p^-1 C (A + B F)^-1 E w (subsystem 2, wind 3 m/s from the north).
      const SubsystemGains& s2 = g.vehicle("helion")->subsystems[1];
      const SilModelLoad m = load_sil_model(testing::data_path("helion/model.json"));
      ASSERT_TRUE(m.error.empty()) << m.error;
      const Eigen::MatrixXd& E2 = m->subsystems[1].E;  // body-frame wind (u_wind, v_wind)
      const Eigen::Vector2d e_ss = s2.K_p.cwiseInverse().asDiagonal() * (s2.C * (s2.A + s2.B * s2.F).inverse() * E2 * Eigen::Vector2d(3, 0));
      // Turbulence (sigma 0.5 m/s) moves it by up to 3 sigma / 3 m/s of that; GPS adds its 4 sigma.
      EXPECT_LE(tracking(v, "Hover"), e_ss.norm() * (1 + 3 * 0.5 / 3) + gps) << e_ss.transpose();
      EXPECT_GE(tracking(v, "Hover"), 0.5 * e_ss.norm());  // the offset is there: the bound is not vacuous
    }
    {
      const RunSummary r = run_scenario(on(testing::scenario("chapter2_circle"), plant), g, dir("circle", plant));
      const VehicleRunSummary& v = vehicle(r, "helion");
      ASSERT_GE(v.mode_timeline.size(), 3u);
      EXPECT_EQ(v.mode_timeline[1].second, CoordinationMode::PathC);
      EXPECT_NEAR(v.mode_timeline[2].first - v.mode_timeline[1].first, 84, 0.02);  // two laps of 62.8 m at 1.5 m/s
      EXPECT_LE(tracking(v, "PathC"), 1.5 / k_p + gps);
      EXPECT_EQ(v.invariant_violation_ticks, 0);
      EXPECT_EQ(v.saturated_ticks, 0);
    }
  }
}

// A second airframe through the same stack: data/synthetic_coupled, one
// coupled subsystem of 8 states and 4 inputs (the HeLion has 3 + 8 states in
// two subsystems of 2 inputs each), designed, exported and flown as data.
double k_p_of_role(const VehicleGains& v, const std::string& role) {
  for (const SubsystemGains& s : v.subsystems)
    for (std::size_t i = 0; i < s.outputs.size(); ++i)
      if (s.outputs[i].role == role) return s.K_p(static_cast<Eigen::Index>(i));
  ADD_FAILURE() << "no output with role " << role;
  return 1;
}

// Flies one vehicle's scenario and checks what every clean flight must show:
// no fault, no envelope violation, no saturated servo, and exactly one mode
// after Start, the mission's own.
RunSummary fly_clean(const Scenario& s, const GainSet& g, const std::string& id, CoordinationMode mission_mode) {
  const RunSummary r = run_scenario(s, g, dir(s.name, s.plant));
  const VehicleRunSummary& v = vehicle(r, id);
  EXPECT_EQ(v.fault, FaultCause::None) << s.name << ": " << to_string(v.fault);
  EXPECT_EQ(v.invariant_violation_ticks, 0) << s.name;
  EXPECT_EQ(v.saturated_ticks, 0) << s.name;
  EXPECT_EQ(v.mode_timeline.size(), 2u) << s.name;
  if (v.mode_timeline.size() >= 2) {
    EXPECT_EQ(v.mode_timeline[1].second, mission_mode) << s.name;
  }
  return r;
}

// An airframe's hover through a wind step and its straight line, on each of `plants`:
// the gain set `gains` (one vehicle, `id`), scenarios <prefix>_hover and <prefix>_line, its model at `model`.
// `drift_expected`: the true height drifts on the nonlinear plant (checked material, so
// the correction below is not vacuous).
void fly_hover_and_line(const std::string& gains, const std::string& id, const std::string& prefix, const std::string& model,
                        std::initializer_list<PlantKind> plants, bool drift_expected) {
  const GainSet& g = testing::loaded_gain_set(gains);
  const VehicleGains& vg = *g.vehicle(id);
  ASSERT_EQ(vg.subsystems.size(), 1u);
  ASSERT_EQ(vg.subsystems[0].states.size(), 8u);
  const double k_p = k_p_of_role(vg, "u");
  for (const PlantKind plant : plants) {
    SCOPED_TRACE(to_string(plant));
    {
      const Scenario s = on(testing::scenario(prefix + "_hover"), plant);
      const RunSummary r = fly_clean(s, g, id, CoordinationMode::Hover);
      const VehicleRunSummary& v = vehicle(r, id);
      // The steady wind's position offset, derived as for the HeLion (Chapter2 test):
      // e = K_p^-1 C (A + B F)^-1 E w, w the body-frame wind (3 m/s from the north, psi ~ 0).
      const SubsystemGains& c = vg.subsystems[0];
      const SilModelLoad m = load_sil_model(testing::data_path(model));
      ASSERT_TRUE(m.error.empty()) << m.error;
      const Eigen::VectorXd e_ss = c.K_p.cwiseInverse().asDiagonal() * (c.C * (c.A + c.B * c.F).inverse() * m->subsystems[0].E *
                                                                       Eigen::Vector3d(3, 0, 0));
      const double horizontal = e_ss.head(2).norm(), gps = gps_allowance(s, k_p);
      EXPECT_LE(tracking(v, "Hover"), horizontal * (1 + 3 * 0.5 / 3) + gps) << e_ss.transpose();
    }
    {
      const Scenario s = on(testing::scenario(prefix + "_line"), plant);
      const RunSummary r = fly_clean(s, g, id, CoordinationMode::Vel);
      const VehicleRunSummary& v = vehicle(r, id);
      // Velocity control at the gain set's command: G is the inner loop's DC inverse, so
      // the true track runs at the commanded speed once the inner loop has settled
      // (the design report: 1.6 s), in calm air and without GPS in the loop.
      const TelemetryRead log = read_telemetry(v.log_file);
      ASSERT_TRUE(log.error.empty()) << log.error;
      std::size_t tx = 0, ty = 0, tz = 0, eu = 0, eth = 0;
      for (std::size_t i = 0; i < log.fields.size(); ++i) {
        if (log.fields[i].name == "true_x") tx = i;
        if (log.fields[i].name == "true_y") ty = i;
        if (log.fields[i].name == "true_z") tz = i;
        if (log.fields[i].name == "est_u") eu = i;
        if (log.fields[i].name == "est_theta") eth = i;
      }
      const double speed = vg.coordination.velocity_command_m_s.x(), flown = s.duration_s - s.vehicles[0].start_mission_s;
      EXPECT_NEAR(log.samples.back()[tx] - log.samples.front()[tx], speed * flown, speed * 2.0);  // within 2 s of lag
      // Velocity control holds the tracked climb output, C_w x: the body's V_zb for a
      // model linearised level, V_zb rotated through the trim attitude for one
      // linearised at a trim (the Lynx: + sin(theta0) u + ...). Flying forward at u with
      // pitch theta0 + theta, eq. (2.4) climbs at u sin(theta0 + theta), the output
      // counts u C_wu; the linear kinematics drop the difference. So on the nonlinear
      // plant the height drifts by the integral of u (sin(theta0 + theta) - C_wu), theta
      // the drag trim's pitch (the synthetic model, level: theta ~ -0.4 deg at 1 m/s,
      // about -0.6 m in 2 minutes; the Lynx: a few cm, where tracking V_zb it climbed
      // 6.8 m), measured from the log's estimates, and is otherwise held as on the
      // linear plant.
      double worst_cross = 0, worst_height = 0, drift = 0;
      const double dt = 1 / s.control_rate_hz;
      double theta0 = 0, c_wu = 0;
      const SubsystemGains& c = vg.subsystems[0];
      for (std::size_t i = 0; i < c.outputs.size(); ++i)
        for (std::size_t j = 0; j < c.states.size(); ++j)
          if (c.outputs[i].role == "w" && c.states[j].role == "u") c_wu = c.C(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      if (plant == PlantKind::Nonlinear) {
        const AirframeLoad a = load_airframe(testing::data_path(model));
        ASSERT_TRUE(a) << a.error;
        theta0 = a->trim_theta_rad;
      }
      for (const auto& row : log.samples) {
        worst_cross = std::max(worst_cross, std::abs(row[ty] - log.samples.front()[ty]));
        if (plant == PlantKind::Nonlinear) drift += row[eu] * (std::sin(theta0 + row[eth]) - c_wu) * dt;
        worst_height = std::max(worst_height, std::abs(row[tz] - log.samples.front()[tz] - drift));
      }
      EXPECT_LT(worst_cross, 0.5);
      EXPECT_LT(worst_height, 0.5);
      if (plant == PlantKind::Nonlinear) {
        if (drift_expected) EXPECT_GT(std::abs(drift), 0.3);  // the drift is there: the correction is not vacuous
        else EXPECT_LT(std::abs(drift), 0.3);
        std::cout << prefix << "_line on the nonlinear plant: height drift from u sin(theta) " << drift << " m, true "
                  << log.samples.back()[tz] - log.samples.front()[tz] << " m\n";
      }
    }
  }
}

TEST(OtherAirframes, TheSyntheticCoupledModelHoldsItsHoverThroughWindAndFliesTheLine) {
  fly_hover_and_line("synthetic_coupled", "synthetic", "synthetic", "synthetic_coupled/model.json", {PlantKind::Linear, PlantKind::Nonlinear},
                     true);
}

// A published airframe (data/lynx: Skogestad & Postlethwaite's Westland Lynx about
// hover, one coupled subsystem), linearised at a trim attitude (3.4 deg pitch,
// -3.1 deg roll) that its rigid body declares, on both plants; its tracked
// outputs are the velocities at that trim, so its line holds the height.
TEST(OtherAirframes, TheWestlandLynxHoldsItsHoverThroughWindAndFliesTheLine) {
  fly_hover_and_line("lynx", "lynx", "lynx", "lynx/model.json", {PlantKind::Linear, PlantKind::Nonlinear}, false);
}

struct FlightTest {
  std::string scenario, gains;
  PlantKind plant;
};
void PrintTo(const FlightTest& t, std::ostream* os) { *os << t.scenario << " with " << t.gains << " on the " << to_string(t.plant) << " plant"; }

class Section54 : public ::testing::TestWithParam<FlightTest> {};

TEST_P(Section54, TheFollowerReachesRingOneAndKeepsTheFormation) {
  const Scenario s = on(testing::scenario(GetParam().scenario), GetParam().plant);
  const GainSet& g = testing::loaded_gain_set(GetParam().gains);
  const RunSummary r = run_scenario(s, g, dir(GetParam().scenario, GetParam().plant));
  const VehicleRunSummary& f = vehicle(r, "follower");
  const FormationGains& fg = *g.vehicle("follower")->formation;
  const double ring_width = fg.R_m / fg.n_r;
  ASSERT_GE(f.time_to_ring1_s, 0) << "never reached ring 1";
  EXPECT_EQ(f.fault, FaultCause::None) << to_string(f.fault);
  EXPECT_EQ(f.fault_time_s, -1);
  EXPECT_EQ(f.invariant_violation_ticks, 0);
  EXPECT_EQ(f.saturated_ticks, 0);
  // Keeping: GPS errors (1 m per receiver, 3 m against a virtual leader) push the
  // estimate across ring 1's edge now and then; the supervisor's C_r^- brings it
  // back. It never gets beyond ring 2, spends most of the time in ring 1, and ends there.
  EXPECT_LE(f.max_ring_after_ring1, 2);
  EXPECT_GE(f.ring1_time_fraction, 0.9);
  EXPECT_LT(f.final_distance_m, ring_width);
  // Section 5.3.1: commands no earlier than tau_d after the crossing; no Zeno behaviour.
  EXPECT_GE(f.min_command_delay_after_crossing_s, fg.tau_d_s - 1e-9);
  EXPECT_GE(f.min_detection_spacing_s, fg.tau_d_s - 1e-9);
  // The commanded field within the table's velocity bound at every tick, also between a crossing and its
  // detection (the field's cell clamped; 1e-9 m/s: rounding). Unclamped, the line test commanded 0.09 m/s over.
  EXPECT_GE(f.velocity_bound_margin_m_s, -1e-9);
  EXPECT_LE(f.velocity_bound_margin_m_s, fg.v_max_m_s);
  for (const auto& v : r.vehicles) EXPECT_EQ(v.invariant_violation_ticks, 0) << v.id;
  // The supervisor's model describes what flies (issue 18's goal: at most 10 % of
  // the detections off the model). Before the keep elements (docs/des.md) every
  // ring-1 crossing was off it: 37/44, 10/14, 29/35, 31/40 on the nonlinear plant.
  EXPECT_GE(f.detections, 3);  // at least the approach, ring by ring
  EXPECT_LE(f.off_model_detection_share(), 0.10) << f.resynchronisations << " of " << f.detections;
  // Theorem 9 against the abstraction (docs/formation.md "Switch blends"): the export found that with
  // Delta t <= tau_d no 2-D switch of the supervisor's model starts a blend outside a blocked facet, so only
  // the switch after an off-model detection (from a field the model does not put there) can cut, at most at
  // its four vertices: the vehicle's own check against the export's, computed apart.
  if (!fg.spherical && fg.smoothing_s <= fg.tau_d_s) {
    EXPECT_LE(f.blend_cuts, 4 * f.resynchronisations);
  }
}

INSTANTIATE_TEST_SUITE_P(FlightTests, Section54,
                         ::testing::Values(FlightTest{"section54_fixed_leader", "flight_test_2d", PlantKind::Linear},
                                           FlightTest{"section54_line", "flight_test_2d", PlantKind::Linear},
                                           FlightTest{"section54_circle", "flight_test_2d", PlantKind::Linear},
                                           FlightTest{"section54_3d", "formation_3d", PlantKind::Linear},
                                           FlightTest{"section54_fixed_leader", "flight_test_2d", PlantKind::Nonlinear},
                                           FlightTest{"section54_line", "flight_test_2d", PlantKind::Nonlinear},
                                           FlightTest{"section54_circle", "flight_test_2d", PlantKind::Nonlinear},
                                           FlightTest{"section54_3d", "formation_3d", PlantKind::Nonlinear}),
                         [](const auto& info) { return info.param.scenario + "_" + to_string(info.param.plant); });

// The follower's true horizontal (with `vertical`, 3-D) acceleration in
// formation, median over the ticks (second differences of the true position
// over 0.2 s, which the rigid body's 5 ms integration ripple does not reach).
double median_true_acceleration(const std::string& log, bool vertical = false) {
  const TelemetryRead t = read_telemetry(log);
  const std::size_t x = testing::column(t, "true_x"), y = testing::column(t, "true_y"), z = testing::column(t, "true_z"),
                    ts = testing::column(t, "t"), active = testing::column(t, "formation_active");
  constexpr std::size_t k = 10;
  std::vector<double> a;
  for (std::size_t i = k; i + k < t.samples.size(); ++i) {
    if (t.samples[i][active] == 0) continue;
    const double dt = t.samples[i][ts] - t.samples[i - k][ts];
    const auto second = [&](std::size_t c) { return (t.samples[i + k][c] - 2 * t.samples[i][c] + t.samples[i - k][c]) / (dt * dt); };
    a.push_back(std::hypot(second(x), second(y), vertical ? second(z) : 0.0));
  }
  if (a.empty()) throw std::runtime_error(log + ": never in formation");
  std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(a.size() / 2), a.end());
  return a[a.size() / 2];
}

// Issue 18, item 4: the Section 5.4 set with its vertex table designed to an
// in-cell command rate of 0.2 m/s^2 (data/formation/flight_test_2d_accel.json;
// the thesis's design commands up to 0.83 m/s^2 there) flies the line and the
// circle on the nonlinear plant: it reaches ring 1 and keeps the formation,
// later (it moves more slowly: 35.3 s against 24.9 s on the line, 49.6 against
// 42.3 on the circle), and the follower accelerates less: measured,
// the median true acceleration fell from 0.13 to 0.04 m/s^2 (line) and from
// 0.24 to 0.18 (circle). The peaks do not fall as much: they come at cell
// switches, where the command may jump (acceleration_bound.hpp).
TEST(AccelerationBound, TheBoundedDesignFliesSection54WithLessAccelerationAndReachesRingOneLater) {
  const GainSet& free = testing::loaded_gain_set("flight_test_2d");
  const GainSet& bounded = testing::loaded_gain_set("flight_test_2d_accel");
  for (const char* name : {"section54_line", "section54_circle"}) {
    SCOPED_TRACE(name);
    const Scenario s = on(testing::scenario(name), PlantKind::Nonlinear);
    const RunSummary a = run_scenario(s, free, dir(std::string(name) + "_free", PlantKind::Nonlinear));
    const RunSummary b = run_scenario(s, bounded, dir(std::string(name) + "_accel", PlantKind::Nonlinear));
    const VehicleRunSummary &fa = vehicle(a, "follower"), &fb = vehicle(b, "follower");
    const FormationGains& fg = *bounded.vehicle("follower")->formation;
    ASSERT_GE(fb.time_to_ring1_s, 0) << "never reached ring 1";
    EXPECT_EQ(fb.fault, FaultCause::None) << to_string(fb.fault);
    EXPECT_EQ(fb.invariant_violation_ticks, 0);
    EXPECT_LE(fb.max_ring_after_ring1, 2);
    // Kept less tightly than the thesis's design (1.0 of the time in ring 1 on both): measured 0.98 (line) and
    // 0.83 (circle): the weaker C0 field gives the GPS drift more of ring 2. The bound's cost, stated in docs/formation.md.
    EXPECT_GE(fb.ring1_time_fraction, 0.8);
    EXPECT_LT(fb.final_distance_m, fg.R_m / fg.n_r);
    EXPECT_GE(fb.velocity_bound_margin_m_s, -1e-9);
    EXPECT_GT(fb.time_to_ring1_s, fa.time_to_ring1_s);
    const double acc_free = median_true_acceleration(fa.log_file), acc_bounded = median_true_acceleration(fb.log_file);
    EXPECT_LT(acc_bounded, 0.8 * acc_free) << acc_bounded << " against " << acc_free << " m/s^2";
  }
}

// The same in 3-D: the Section 4.6.4 set with its spherical table designed to
// 0.2 m/s^2 (data/formation/simulation_3d_accel.json: entries over it scaled
// down; the unbounded table's bound reaches 3.6 m/s^2 in rings 1-2) flies
// flight test 4 on the nonlinear plant: it reaches ring 1 and keeps the
// formation, later, and accelerates less (median true 3-D acceleration).
// Measured: ring 1 after 66.2 s against 46.3 s, ring-1 share 0.98 against
// 1.00, median true acceleration 0.26 against 0.35 m/s^2.
TEST(AccelerationBound, TheBounded3DDesignFliesTheThreeDimensionalTestWithLessAcceleration) {
  const GainSet& free = testing::loaded_gain_set("formation_3d");
  const GainSet& bounded = testing::loaded_gain_set("formation_3d_accel");
  const Scenario s = on(testing::scenario("section54_3d"), PlantKind::Nonlinear);
  const RunSummary a = run_scenario(s, free, dir("section54_3d_free", PlantKind::Nonlinear));
  const RunSummary b = run_scenario(s, bounded, dir("section54_3d_accel", PlantKind::Nonlinear));
  const VehicleRunSummary &fa = vehicle(a, "follower"), &fb = vehicle(b, "follower");
  const FormationGains& fg = *bounded.vehicle("follower")->formation;
  ASSERT_GE(fa.time_to_ring1_s, 0);
  ASSERT_GE(fb.time_to_ring1_s, 0) << "never reached ring 1";
  EXPECT_EQ(fb.fault, FaultCause::None) << to_string(fb.fault);
  EXPECT_EQ(fb.invariant_violation_ticks, 0);
  EXPECT_LE(fb.max_ring_after_ring1, 2);
  EXPECT_LT(fb.final_distance_m, fg.R_m / fg.n_r);
  EXPECT_GE(fb.velocity_bound_margin_m_s, -1e-9);
  EXPECT_GT(fb.time_to_ring1_s, fa.time_to_ring1_s);
  const double acc_free = median_true_acceleration(fa.log_file, true), acc_bounded = median_true_acceleration(fb.log_file, true);
  std::cout << "3-D: ring 1 after " << fa.time_to_ring1_s << " s (free) and " << fb.time_to_ring1_s << " s (bounded); ring-1 share "
            << fa.ring1_time_fraction << " and " << fb.ring1_time_fraction << "; median true acceleration " << acc_free << " and "
            << acc_bounded << " m/s^2\n";
  EXPECT_LT(acc_bounded, 0.8 * acc_free) << acc_bounded << " against " << acc_free << " m/s^2";
}

// Issue 18, reconfiguration of one follower: 60 s into its mission the
// follower's slot moves 10 m further behind the leader
// (data/missions/follower_reconfigure.json). Its supervisor restarts in the
// cell its estimate is in relative to the new slot (ring 2), with no detection
// and no resynchronisation; it reaches ring 1 of the new slot (measured: 3.3 s
// after the switch on both plants, from 7.7 m) and keeps it; the run summary
// records the reconfiguration and its time to ring 1. Before the restart the switch
// was confirmed tau_d later as a crossing the supervisor did not expect (1 of
// 6 detections off the model) and the peak servo rose from 0.12 to 0.21 rad.
TEST(Reconfiguration, TheFollowerTakesItsNewSlotWithTheSupervisorRestartedThere) {
  const GainSet& g = testing::loaded_gain_set("flight_test_2d");
  const FormationGains& fg = *g.vehicle("follower")->formation;
  for (const PlantKind plant : kPlants) {
    SCOPED_TRACE(to_string(plant));
    const Scenario s = on(testing::scenario("section54_line_reconfigure"), plant);
    const RunSummary r = run_scenario(s, g, dir("reconfigure", plant));
    const VehicleRunSummary& f = vehicle(r, "follower");
    EXPECT_EQ(f.fault, FaultCause::None) << to_string(f.fault);
    EXPECT_EQ(f.invariant_violation_ticks, 0);
    EXPECT_EQ(f.resynchronisations, 0);
    EXPECT_LT(f.final_true_distance_m, fg.R_m / fg.n_r);  // to the new slot
    const TelemetryRead t = read_telemetry(f.log_file);
    const std::size_t ts = testing::column(t, "t"), ring = testing::column(t, "ring"), detection = testing::column(t, "detection");
    // The summary records the switch at start_mission_s + the first task's 60 s; the interface flies the new slot from the next tick.
    ASSERT_EQ(f.reconfigurations.size(), 1u);
    const double switched = f.reconfigurations[0].t_s;
    EXPECT_NEAR(switched, 61, 1e-9);
    std::size_t k = 0;
    while (k < t.samples.size() && t.samples[k][ts] <= switched + 1e-9) ++k;
    ASSERT_LT(k + 1, t.samples.size());
    EXPECT_GE(t.samples[k][ring], 2) << "the new slot is 10 m away: the estimate starts outside its ring 1";
    EXPECT_EQ(t.samples[k][detection], 0);
    std::size_t back = k;
    while (back < t.samples.size() && t.samples[back][ring] != 1) ++back;
    ASSERT_LT(back, t.samples.size()) << "never back in ring 1";
    EXPECT_LT(t.samples[back][ts] - switched, 15);
    // The summary says the same: where to, and the time to the new ring 1.
    EXPECT_NEAR((f.reconfigurations[0].offset_m - Eigen::Vector3d(-15, -15, 0)).norm(), 0, 1e-12);
    EXPECT_NEAR(f.reconfigurations[0].time_to_ring1_s, t.samples[back][ts] - switched, 1e-9);
    EXPECT_LT(f.time_to_ring1_s, 40);  // the first slot's, from the Formation entry
    // The keeping figures cover the time in ring 1 of the slot being flown to, not the commanded move.
    EXPECT_LE(f.max_ring_after_ring1, 2);
    EXPECT_LT(f.worst_true_distance_after_ring1_m, fg.R_m / fg.n_r + 2);
    int in_ring1 = 0, after = 0;
    for (std::size_t i = back; i < t.samples.size(); ++i, ++after) {
      in_ring1 += t.samples[i][ring] == 1;
      EXPECT_LE(t.samples[i][ring], 2) << "at " << t.samples[i][ts] << " s";
    }
    EXPECT_GE(in_ring1, 0.9 * after);
  }
}

// Issue 18: four followers take their wedge slots; every pair of the five
// vehicles keeps the scenario's separation (true positions, every tick), which
// data/formation/wedge_4_flight.json proves the followers' own supervisors keep
// from these starts (and 6 m around them, where the estimates may place the
// followers) with 5.3 m of position uncertainty each (tests/design).
TEST(MultiFollower, FourFollowersTakeTheirWedgeSlotsAndEveryPairKeepsItsSeparation) {
  const GainSet& g = testing::loaded_gain_set("wedge_4");
  for (const PlantKind plant : kPlants) {
    SCOPED_TRACE(to_string(plant));
    const Scenario s = on(testing::scenario("wedge_4_line"), plant);
    ASSERT_EQ(s.separation_m, 3);
    const RunSummary r = run_scenario(s, g, dir("wedge_4", plant));
    ASSERT_EQ(r.pairs.size(), 10u);  // 5 choose 2
    EXPECT_EQ(r.separation_violations(), 0);
    for (const PairSeparation& p : r.pairs) {
      EXPECT_GE(p.min_true_separation_m, s.separation_m) << p.a << "-" << p.b << " at " << p.t_s << " s";
      EXPECT_GE(p.t_s, 0);
    }
    // The judge itself: the least separation recomputed from two followers' logs (true_x, true_y, true_z).
    const TelemetryRead a = read_telemetry(r.vehicles[1].log_file), b = read_telemetry(r.vehicles[3].log_file);
    const auto col = [](const TelemetryRead& t, const std::string& n) { return testing::column(t, n); };
    ASSERT_EQ(a.samples.size(), b.samples.size());
    double least = 1e300;
    for (std::size_t k = 0; k < a.samples.size(); ++k) {
      double d2 = 0;
      for (const char* n : {"true_x", "true_y", "true_z"}) d2 += std::pow(a.samples[k][col(a, n)] - b.samples[k][col(b, n)], 2);
      least = std::min(least, std::sqrt(d2));
    }
    const auto pair13 = std::find_if(r.pairs.begin(), r.pairs.end(), [](const PairSeparation& p) { return p.a == "f1" && p.b == "f3"; });
    ASSERT_NE(pair13, r.pairs.end());
    EXPECT_NEAR(pair13->min_true_separation_m, least, 1e-9);
    for (const char* id : {"f1", "f2", "f3", "f4"}) {
      SCOPED_TRACE(id);
      const VehicleRunSummary& f = vehicle(r, id);
      const FormationGains& fg = *g.vehicle(id)->formation;
      ASSERT_GE(f.time_to_ring1_s, 0) << "never reached ring 1";
      EXPECT_EQ(f.fault, FaultCause::None) << to_string(f.fault);
      EXPECT_EQ(f.invariant_violation_ticks, 0);
      EXPECT_LE(f.max_ring_after_ring1, 2);
      EXPECT_LT(f.final_distance_m, fg.R_m / fg.n_r);
      EXPECT_LE(f.off_model_detection_share(), 0.10) << f.resynchronisations << " of " << f.detections;
    }
    // Every follower flies to its own slot: the gain set carries one per follower, 40 m apart.
    EXPECT_NEAR((g.vehicle("f1")->formation->desired_offset_m - g.vehicle("f3")->formation->desired_offset_m).norm(), 40, 1e-9);
    EXPECT_NEAR((g.vehicle("f1")->formation->desired_offset_m - g.vehicle("f2")->formation->desired_offset_m).norm(), 80 / std::sqrt(2.0), 1e-9);
  }
}

// Eight followers on a ring (data/formation/ring_8_flight.json: their own
// supervisors keep the eight neighbouring pairs apart from these starts).
TEST(MultiFollower, EightFollowersTakeTheirRingSlotsAndEveryPairKeepsItsSeparation) {
  const GainSet& g = testing::loaded_gain_set("ring_8");
  for (const PlantKind plant : kPlants) {
    SCOPED_TRACE(to_string(plant));
    const Scenario s = on(testing::scenario("ring_8_line"), plant);
    const RunSummary r = run_scenario(s, g, dir("ring_8", plant), {}, RunOptions{false});
    ASSERT_EQ(r.pairs.size(), 36u);  // 9 choose 2
    EXPECT_EQ(r.separation_violations(), 0);
    for (const PairSeparation& p : r.pairs) EXPECT_GE(p.min_true_separation_m, s.separation_m) << p.a << "-" << p.b;
    int detections = 0, off_model = 0;
    for (int k = 1; k <= 8; ++k) {
      const std::string id = "f" + std::to_string(k);
      SCOPED_TRACE(id);
      const VehicleRunSummary& f = vehicle(r, id);
      const FormationGains& fg = *g.vehicle(id)->formation;
      EXPECT_NEAR(fg.desired_offset_m.norm(), 40 / (2 * std::sin(M_PI / 8)), 1e-9);  // on the ring
      ASSERT_GE(f.time_to_ring1_s, 0) << "never reached ring 1";
      EXPECT_EQ(f.fault, FaultCause::None) << to_string(f.fault);
      EXPECT_EQ(f.invariant_violation_ticks, 0);
      EXPECT_LE(f.max_ring_after_ring1, 2);
      EXPECT_LT(f.final_distance_m, fg.R_m / fg.n_r);
      detections += f.detections, off_model += f.resynchronisations;
    }
    std::cout << "ring_8_line on the " << to_string(plant) << " plant: " << off_model << " of " << detections
              << " detections off the supervisor's model\n";
    // The goal over the ring: at most 10 % (1 of 7 before the detector's vertex rule: f7's first
    // estimate 0.14 m from an edge of its start cell, carried across it and ring 1 together).
    EXPECT_LE(10 * off_model, detections);
  }
}

// A chain (data/gainsets/column_4_chain.json): each follower flies relative to
// the one ahead of it, f1 to the leader. Each starts 6 m east of where its
// reference's start puts its slot: in ring 2 of its partition, where relative
// to the leader's slot f3 would start 18 m out (ring 5) and f4 24 m, beyond
// the horizon; the summary's start cell tells which frame was flown.
TEST(MultiFollower, AChainOfFourFollowersFliesEachRelativeToTheOneAhead) {
  const GainSet& g = testing::loaded_gain_set("column_4_chain");
  EXPECT_EQ(g.vehicle("f1")->formation->reference, "leader");
  for (int k = 2; k <= 4; ++k) {
    const VehicleGains& v = *g.vehicle("f" + std::to_string(k));
    EXPECT_EQ(v.formation->reference, "f" + std::to_string(k - 1));
    EXPECT_EQ(chain_depth(g, v), k);
    EXPECT_NEAR((v.formation->desired_offset_m - Eigen::Vector3d(-40, 0, 0)).norm(), 0, 1e-9);  // relative to the one ahead
  }
  for (const PlantKind plant : kPlants) {
    SCOPED_TRACE(to_string(plant));
    const Scenario s = on(testing::scenario("column_4_chain_line"), plant);
    const RunSummary r = run_scenario(s, g, dir("column_4_chain", plant), {}, RunOptions{false});
    ASSERT_EQ(r.pairs.size(), 10u);
    EXPECT_EQ(r.separation_violations(), 0);
    for (const PairSeparation& p : r.pairs) EXPECT_GE(p.min_true_separation_m, s.separation_m) << p.a << "-" << p.b;
    for (int k = 1; k <= 4; ++k) {
      const std::string id = "f" + std::to_string(k);
      SCOPED_TRACE(id);
      const VehicleRunSummary& f = vehicle(r, id);
      const FormationGains& fg = *g.vehicle(id)->formation;
      ASSERT_GE(f.formation_start_cell, 0);
      EXPECT_LE(f.formation_start_cell / fg.n_theta + 1, 3) << "started in ring " << f.formation_start_cell / fg.n_theta + 1;
      ASSERT_GE(f.time_to_ring1_s, 0) << "never reached ring 1";
      EXPECT_EQ(f.fault, FaultCause::None) << to_string(f.fault);
      EXPECT_EQ(f.invariant_violation_ticks, 0);
      EXPECT_LE(f.max_ring_after_ring1, 2);
      EXPECT_LT(f.final_distance_m, fg.R_m / fg.n_r);
      // The truth against the reference's truth plus the offset: within ring 1 and the relative GPS error (3 sigma of sqrt 2 x 1 m).
      EXPECT_LT(f.final_true_distance_m, fg.R_m / fg.n_r + 3 * std::sqrt(2.0));
      EXPECT_LE(f.off_model_detection_share(), 0.10) << f.resynchronisations << " of " << f.detections;
      // The broadcast command passes through a lag of Theorem 9's Delta t (TickOutput::broadcast_velocity), so
      // its steps do not add up along the chain: measured 0.08-0.10 rad at every depth (0.09, 0.18, 0.27,
      // 0.33 rad for f1 to f4 when the bare command was sent).
      EXPECT_LE(f.peak_servo_rad, 1.25 * vehicle(r, "f1").peak_servo_rad) << "f1: " << vehicle(r, "f1").peak_servo_rad << " rad";
    }
  }
}

// A chain in a 4.9 m/s wind (from 50 s, the campaign's sample 0): each
// follower feeds forward its reference's commanded velocity
// (TickOutput::broadcast_velocity), so the wind that pushes the whole column pushes each
// follower and its reference alike and f2 to f4 end in ring 1 of their
// references, none faulting. Feeding forward the measured velocity instead,
// f2 and f3 ended 27 and 30 m out and f4 left the velocity envelope at 55.9 s
// chasing f3 (measured before the change; f1, referenced to the leader
// without horizontal hold, is blown 32 m out either way, docs/campaign.md).
TEST(MultiFollower, AChainInTheWindFeedsForwardItsReferencesCommand) {
  const GainSet& g = testing::loaded_gain_set("column_4_chain");
  Scenario s = on(testing::scenario("column_4_chain_line"), PlantKind::Nonlinear);
  s.sil.wind_steps = {{50.0, Eigen::Vector3d(4.9, 0.8, 0)}};
  const RunSummary r = run_scenario(s, g, dir("column_4_chain_wind", PlantKind::Nonlinear), {}, RunOptions{false});
  EXPECT_EQ(r.separation_violations(), 0);
  for (int k = 1; k <= 4; ++k) {
    SCOPED_TRACE("f" + std::to_string(k));
    const VehicleRunSummary& f = vehicle(r, "f" + std::to_string(k));
    EXPECT_EQ(f.fault, FaultCause::None) << to_string(f.fault);
    const FormationGains& fg = *g.vehicle("f" + std::to_string(k))->formation;
    if (k > 1) EXPECT_LT(f.final_distance_m, fg.R_m / fg.n_r);
  }
}

TEST(MultiFollower, TheSummaryNamesEveryPairAndAScenarioSeparationIsChecked) {
  const RunSummary r = run_scenario(on(testing::scenario("wedge_4_line"), PlantKind::Linear), testing::loaded_gain_set("wedge_4"),
                                    dir("wedge_4_summary", PlantKind::Linear), {}, RunOptions{false});
  const auto j = nlohmann::json::parse(r.json());
  EXPECT_EQ(j["separation"]["limit_m"], 3);
  EXPECT_EQ(j["separation"]["violations"], 0);
  ASSERT_EQ(j["separation"]["pairs"].size(), 10u);
  EXPECT_EQ(j["separation"]["pairs"][0]["a"], "leader");
  EXPECT_EQ(j["separation"]["pairs"][9]["b"], "f4");
  // A limit above what flew is reported as violations, not hidden.
  RunSummary tighter = r;
  tighter.separation_m = 40;  // the closest pair flew 35 m apart
  EXPECT_GT(tighter.separation_violations(), 0);
  for (const char* bad : {"0", "-3", "1e4", "\"3\""}) {
    std::string text = *common::read_file(testing::data_path("scenarios/wedge_4_line.json"));
    const std::string from = "\"separation_m\": 3";
    ASSERT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), std::string("\"separation_m\": ") + bad);
    const ScenarioLoad l = parse_scenario(text, testing::data_path("scenarios/wedge_4_line.json"));
    EXPECT_FALSE(l) << bad;
    EXPECT_NE(l.error.find("/separation_m"), std::string::npos) << l.error;
  }
}

// A true state gone non-finite must not let the pair judge keep the last
// finite minimum (a NaN compares false with everything): the loss is sticky,
// reported as null, and a violation of any limit.
TEST(MultiFollower, PairSeparationIsStickyNaNAndCountsAsAViolation) {
  PairSeparation p{"f1", "f2"};
  p.record(12, 0.1);
  p.record(8, 0.2);
  p.record(9, 0.3);
  EXPECT_EQ(p.min_true_separation_m, 8);
  EXPECT_EQ(p.t_s, 0.2);
  p.record(std::numeric_limits<double>::quiet_NaN(), 0.4);
  p.record(1, 0.5);  // finite again: the ticks in between are unknown
  EXPECT_TRUE(p.lost());
  EXPECT_EQ(p.t_s, 0.4);
  RunSummary r;
  r.separation_m = 3;
  r.pairs = {PairSeparation{"a", "b", 50, 1}, p};
  EXPECT_EQ(r.separation_violations(), 1);
  const auto j = nlohmann::json::parse(r.json());
  EXPECT_TRUE(j["separation"]["pairs"][1]["min_true_separation_m"].is_null());
  EXPECT_EQ(j["separation"]["violations"], 1);
}

// Issue 18: break around a declared obstacle and re-form. The gain set's slot
// runs through the mast; flown with it (the plain line mission), the follower
// hits it, which the summary says. The shipped mission takes the slot behind the
// leader past the mast and re-forms after: every vehicle stays 3 m clear of it
// and of each other, and each new slot's ring 1 is reached.
TEST(Obstacle, TheFollowerBreaksFormationAroundTheMastAndReforms) {
  const GainSet& g = testing::loaded_gain_set("flight_test_2d");
  const Scenario shipped = testing::scenario("section54_line_obstacle");
  ASSERT_EQ(shipped.obstacles.size(), 1u);
  for (const PlantKind plant : kPlants) {
    SCOPED_TRACE(to_string(plant));
    const RunSummary r = run_scenario(on(shipped, plant), g, dir("obstacle", plant));
    const VehicleRunSummary& f = vehicle(r, "follower");
    EXPECT_EQ(f.fault, FaultCause::None) << to_string(f.fault);
    EXPECT_EQ(vehicle(r, "leader").fault, FaultCause::None);
    EXPECT_EQ(f.invariant_violation_ticks, 0);
    ASSERT_EQ(r.clearances.size(), 2u);  // leader and follower against the mast
    EXPECT_EQ(r.obstacle_violations(), 0);
    for (const ObstacleClearance& c : r.clearances) EXPECT_GE(c.min_clearance_m, 3) << c.vehicle << " at " << c.t_s << " s";
    EXPECT_EQ(r.separation_violations(), 0);
    ASSERT_EQ(f.reconfigurations.size(), 2u);
    EXPECT_NEAR(f.reconfigurations[0].t_s, 31, 1e-9);
    EXPECT_NEAR(f.reconfigurations[1].t_s, 91, 1e-9);
    for (const auto& rc : f.reconfigurations) {
      EXPECT_GE(rc.time_to_ring1_s, 0) << "ring 1 of the slot taken at " << rc.t_s << " s never reached";
      EXPECT_LT(rc.time_to_ring1_s, 40) << rc.t_s;
    }
    // The summary's clearance against one recomputed from the follower's log (its truth columns, north and east).
    const TelemetryRead t = read_telemetry(f.log_file);
    const std::size_t tn = testing::column(t, "true_x"), te = testing::column(t, "true_y");
    double least = std::numeric_limits<double>::infinity();
    for (const auto& row : t.samples) least = std::min(least, std::hypot(row[tn] - 55.0, row[te] + 15.0) - 3.0);
    const ObstacleClearance& fc = r.clearances[1];
    ASSERT_EQ(fc.vehicle, "follower");
    EXPECT_NEAR(fc.min_clearance_m, least, 1e-9);

    // The same flight without the break: the slot runs through the mast, and so does the follower.
    Scenario plain = on(shipped, plant);
    plain.vehicles[1].mission = testing::scenario("section54_line").vehicles[1].mission;
    const RunSummary hit = run_scenario(plain, g, dir("obstacle_plain", plant), {}, RunOptions{false});
    EXPECT_GT(hit.obstacle_violations(), 0);
    EXPECT_LT(hit.clearances[1].min_clearance_m, 0) << "the follower flies through the mast's 3 m radius";
  }
}

TEST(Obstacle, BadObstaclesAreRefusedNamingTheField) {
  const std::string file = testing::data_path("scenarios/section54_line_obstacle.json");
  const std::string text = *common::read_file(file);
  const std::string from = "\"radius_m\": 3.0";
  ASSERT_NE(text.find(from), std::string::npos);
  auto with = [&](const std::string& replacement) {
    std::string t = text;
    t.replace(t.find(from), from.size(), replacement);
    return parse_scenario(t, file);
  };
  ASSERT_TRUE(with(from));
  for (const char* bad : {"\"radius_m\": 0", "\"radius_m\": -1", "\"radius_m\": 1e4", "\"radius_m\": \"3\""}) {
    const ScenarioLoad l = with(bad);
    EXPECT_FALSE(l) << bad;
    EXPECT_NE(l.error.find("/obstacles/0/radius_m"), std::string::npos) << l.error;
  }
  const ScenarioLoad extra = with(from + ", \"height_m\": 10");
  EXPECT_NE(extra.error.find("/obstacles/0/height_m: unknown field"), std::string::npos) << extra.error;
  // A mast on the leader's start (0, 0, 10) is refused: a vehicle cannot start inside one.
  std::string on_leader = text;
  const std::size_t at = on_leader.find("\"center_m\"");
  ASSERT_NE(at, std::string::npos);
  const std::size_t open = on_leader.find('[', at), close = on_leader.find(']', at);
  on_leader.replace(open, close - open + 1, "[1.0, 0.0]");
  const ScenarioLoad inside = parse_scenario(on_leader, file);
  EXPECT_NE(inside.error.find("\"leader\" starts within the obstacle"), std::string::npos) << inside.error;
}

// A mission's own Formation offset is judged as a gain set's is (the airframe
// allows 2 to 100 m from the leader): a mission file could otherwise send a
// follower 1 000 km away past every check of the set.
TEST(MissionOffsets, AreJudgedAgainstTheAirframesFormationGeometry) {
  const std::string dir = testing::run_dir("mission_offsets");
  std::string text = *common::read_file(testing::data_path("scenarios/section45_collision.json"));
  auto replace = [&](const std::string& from, const std::string& to) {
    ASSERT_NE(text.find(from), std::string::npos) << from;
    text.replace(text.find(from), from.size(), to);
  };
  replace("\"../helion/model.json\"", "\"" + testing::data_path("helion/model.json") + "\"");
  replace("\"../missions/hover.json\"", "\"" + testing::data_path("missions/hover.json") + "\"");
  replace("\"../missions/follower_collision_2d.json\"", "\"" + dir + "/far.json\"");
  for (const auto& [offset, refused] : {std::pair{"[1e6, 0, 0]", true}, std::pair{"[1, 0, 0]", true}, std::pair{"[-9.7, -2.4, 0]", false}}) {
    std::ofstream(dir + "/far.json") << "{\"schema\": \"hfc.mission/1\", \"name\": \"far\", \"tasks\": [{\"mode\": \"Formation\", \"offset_m\": "
                                     << offset << "}]}";
    const Scenario sc = parse_scenario(text, dir + "/scenario.json").get();
    const std::string e = check_mission_offsets(sc);
    if (refused) {
      EXPECT_NE(e.find("vehicle \"follower\": " + dir + "/far.json: /tasks/0/offset_m:"), std::string::npos) << e;
      EXPECT_NE(e.find("this vehicle allows 2 to 100 m"), std::string::npos) << e;
      EXPECT_THROW(run_scenario(sc, testing::loaded_gain_set("simulation_2d"), dir + "/run", {}, RunOptions{false}), std::invalid_argument);
    } else {
      EXPECT_EQ(e, "") << offset;
    }
  }
}

// The follower's confirmed cells from its log, in order, with whether an alarm was raised there.
std::vector<std::pair<int, bool>> cells_flown(const std::string& log) {
  const TelemetryRead r = read_telemetry(log);
  std::size_t cell = 0, alarm = 0;
  for (std::size_t i = 0; i < r.fields.size(); ++i) {
    if (r.fields[i].name == "cell") cell = i;
    if (r.fields[i].name == "alarm") alarm = i;
  }
  std::vector<std::pair<int, bool>> out;
  for (const auto& row : r.samples) {
    const int c = static_cast<int>(row[cell]);
    if (c < 0) continue;
    if (out.empty() || out.back().first != c) out.emplace_back(c, false);
    out.back().second = out.back().second || row[alarm] != 0;
  }
  return out;
}

TEST(CollisionAvoidance, Section45TurnsToTheNextSectorThenReachesRingOne) {
  for (const PlantKind plant : kPlants) {
    SCOPED_TRACE(to_string(plant));
    const GainSet& g = testing::loaded_gain_set("simulation_2d");
    const RunSummary r = run_scenario(on(testing::scenario("section45_collision"), plant), g, dir("collision2d", plant));
    const auto cells = cells_flown(vehicle(r, "follower").log_file);
    const int S = g.vehicle("follower")->formation->n_theta;  // sectors (cells convention)
    auto ring = [&](int c) { return c / S + 1; };
    auto sector = [&](int c) { return c % S + 1; };
    ASSERT_GE(cells.size(), 3u);
    EXPECT_EQ(ring(cells[0].first), 4);
    EXPECT_EQ(sector(cells[0].first), 1);
    EXPECT_TRUE(cells[0].second) << "no collision alarm in R(4,1)";
    EXPECT_EQ(ring(cells[1].first), 4);  // the turn: R(4,2), as the thesis describes
    EXPECT_EQ(sector(cells[1].first), 2);
    for (std::size_t k = 2; k < cells.size() && ring(cells[k - 1].first) > 1; ++k)
      EXPECT_EQ(ring(cells[k].first), ring(cells[k - 1].first) - 1) << "then inwards, ring by ring";
    EXPECT_GE(vehicle(r, "follower").time_to_ring1_s, 0);
  }
}

TEST(CollisionAvoidance, Section464TurnsToTheNextSectorThenMovesInRingByRing) {
  for (const PlantKind plant : kPlants) {
    SCOPED_TRACE(to_string(plant));
    const GainSet& g = testing::loaded_gain_set("formation_3d");
    const RunSummary r = run_scenario(on(testing::scenario("section464_collision"), plant), g, dir("collision3d", plant));
    const auto cells = cells_flown(vehicle(r, "follower").log_file);
    const FormationGains& f = *g.vehicle("follower")->formation;
    const int S = f.n_theta, K = f.n_phi;
    auto id = [&](int c) { return std::array<int, 3>{c / (S * K) + 1, (c / K) % S + 1, c % K + 1}; };
    ASSERT_GE(cells.size(), 3u);
    EXPECT_EQ(id(cells[0].first), (std::array<int, 3>{8, 13, 5}));
    EXPECT_TRUE(cells[0].second) << "no collision alarm in R(8,13,5)";
    EXPECT_EQ(id(cells[1].first), (std::array<int, 3>{8, 14, 5}));
    for (std::size_t k = 2; k < cells.size() && id(cells[k - 1].first)[0] > 1; ++k)
      EXPECT_EQ(id(cells[k].first)[0], id(cells[k - 1].first)[0] - 1);
    EXPECT_GE(vehicle(r, "follower").time_to_ring1_s, 0);
  }
}

TEST(LinkLoss, TheFollowerHoldsRelativeToTheLastLeaderStateThenGoesToEmergency) {
  Scenario s = testing::scenario("section54_line");
  s.events.push_back({ScenarioEvent::Kind::KillLink, 60.0, "leader"});
  const RunSummary r = run_scenario(s, testing::loaded_gain_set("flight_test_2d"), testing::run_dir("linkloss"));
  const VehicleRunSummary& f = vehicle(r, "follower");
  EXPECT_EQ(f.fault, FaultCause::LeaderLinkLost) << to_string(f.fault);
  const FormationOptions policy;
  EXPECT_NEAR(f.fault_time_s, 60 + policy.link_lost_s, 0.05);
  EXPECT_EQ(f.emergency_time_s, f.fault_time_s);
  // In between, the link reads Holding and the formation goes on.
  const TelemetryRead log = read_telemetry(f.log_file);
  std::size_t link = 0, t = 0, active = 0;
  for (std::size_t i = 0; i < log.fields.size(); ++i) {
    if (log.fields[i].name == "link") link = i;
    if (log.fields[i].name == "t") t = i;
    if (log.fields[i].name == "formation_active") active = i;
  }
  int holding = 0;
  for (const auto& row : log.samples)
    if (row[t] > 61.1 && row[t] < 64.9) {
      EXPECT_EQ(row[link], static_cast<double>(LinkState::Holding)) << row[t];
      EXPECT_EQ(row[active], 1);
      ++holding;
    }
  EXPECT_GT(holding, 150);
}

// With position hold, the Emergency a lost leader link raises holds the
// follower where it began (emergency_holds_position): in a 3 m/s cross wind
// after the fault, zero velocity alone drifts with the wind. The velocity
// modes' band (1.9 m, sized for the formation's demand) limits what the hold
// opposes: it slows the drift but does not stop it; the set's emergency band
// (6.9 m, judged for Emergency's zero command) holds. Measured: 60 m, 30 m
// (still drifting at the end) and 8.9 m at worst from where it began (the
// shipped set holds the heading too; before it, 26 and 8.6 m).
TEST(LinkLoss, WithPositionHoldTheFollowerHoldsItsEmergencyPositionInAWind) {
  // The true distance from where the emergency began (the worst after it
  // stopped, 8 s on: it flew at 1 m/s; at 100 s; at the end), and the estimate's
  // largest per-axis distance from where it began (the hold reference slides
  // only once the estimate is beyond the band on an axis).
  struct Drift {
    double worst = 0, at_100 = 0, last = 0, estimate_axis = 0;
  };
  auto drift = [](const GainSet& g, const std::string& name) {
    Scenario s = testing::scenario("section54_line");
    s.duration_s = 150;
    s.events.push_back({ScenarioEvent::Kind::KillLink, 60.0, "leader"});
    s.sil.wind_steps = {{70.0, Eigen::Vector3d(0, 3, 0)}};
    const RunSummary r = run_scenario(s, g, testing::run_dir("linkloss_wind_" + name));
    const VehicleRunSummary& f = vehicle(r, "follower");
    EXPECT_EQ(f.fault, FaultCause::LeaderLinkLost) << name;
    const TelemetryRead log = read_telemetry(f.log_file);
    const std::size_t t = testing::column(log, "t"), x = testing::column(log, "true_x"), y = testing::column(log, "true_y"),
                      ex = testing::column(log, "est_x"), ey = testing::column(log, "est_y");
    Eigen::Vector2d began = Eigen::Vector2d::Constant(std::nan("")), began_est = began;
    Drift d;
    for (const auto& row : log.samples) {
      if (row[t] < f.emergency_time_s) continue;
      if (std::isnan(began.x())) began << row[x], row[y], began_est << row[ex], row[ey];
      d.last = (Eigen::Vector2d(row[x], row[y]) - began).norm();
      d.estimate_axis = std::max(d.estimate_axis, (Eigen::Vector2d(row[ex], row[ey]) - began_est).cwiseAbs().maxCoeff());
      if (row[t] >= f.emergency_time_s + 8) d.worst = std::max(d.worst, d.last);
      if (row[t] <= 100) d.at_100 = d.last;
    }
    std::cout << name << ": " << d.worst << " m at worst, " << d.at_100 << " m at 100 s, " << d.last << " m at the end; estimate "
              << d.estimate_axis << " m on an axis\n";
    return d;
  };
  const GainSet& shipped = testing::loaded_gain_set("flight_test_2d_hold");
  ASSERT_EQ(shipped.vehicle("follower")->coordination.emergency_hold_band_m, 6.9);
  GainSet band_only = shipped;  // the velocity modes' band in Emergency too
  for (auto& v : band_only.vehicles) v.coordination.emergency_hold_band_m = 0;
  const Drift plain = drift(testing::loaded_gain_set("flight_test_2d"), "plain");
  const Drift held = drift(band_only, "band");
  const Drift emergency = drift(shipped, "emergency_band");
  EXPECT_LT(held.worst, 0.5 * plain.worst);
  EXPECT_GT(held.estimate_axis, 1.9) << "the 1.9 m band slides in this wind";
  EXPECT_LT(emergency.worst, 0.4 * held.worst);
  EXPECT_LE(emergency.estimate_axis, 6.9) << "the emergency band holds: its reference never slid";
  EXPECT_LT(emergency.last - emergency.at_100, 0.3 * (held.last - held.at_100));
}

// Heading hold (docs/gain-set.md): the leader's P yaw-rate loop leaves a steady
// rate error under a crosswind's yaw moment, so in Vel mode it turns on and on;
// holding the heading keeps it within the band. The Section 5.4 line on the
// nonlinear plant with a 3 m/s wind from the west from 20 s, the shipped hold
// set ("xyzh", 0.3 rad band) and the same without "h" (the vehicle judges the changed set).
TEST(HeadingHold, TheLeaderKeepsItsHeadingInACrosswind) {
  auto turned = [](const GainSet& g, const std::string& name) {
    Scenario s = testing::scenario("section54_line");
    s.sil.wind_steps = {{20.0, Eigen::Vector3d(0, 3, 0)}};
    const RunSummary r = run_scenario(s, g, testing::run_dir("heading_hold_" + name));
    const VehicleRunSummary& l = vehicle(r, "leader");
    EXPECT_EQ(l.fault, FaultCause::None) << name;
    const TelemetryRead log = read_telemetry(l.log_file);
    const std::size_t t = testing::column(log, "t"), psi = testing::column(log, "true_psi"), mode = testing::column(log, "coordination_mode");
    double at_wind = std::nan(""), worst = 0;
    for (const auto& row : log.samples) {
      if (row[t] < 20 || row[mode] != static_cast<double>(CoordinationMode::Vel)) continue;
      if (std::isnan(at_wind)) at_wind = row[psi];
      worst = std::max(worst, std::abs(wrap_angle(row[psi] - at_wind)));
    }
    std::cout << name << ": the leader's heading turned up to " << worst << " rad in the wind\n";
    EXPECT_FALSE(std::isnan(at_wind)) << name << ": the leader never flew Vel in the wind";
    return worst;
  };
  const GainSet& shipped = testing::loaded_gain_set("flight_test_2d_hold");
  ASSERT_EQ(shipped.vehicle("leader")->coordination.hold_axes, kHoldPosition | kHoldHeading);
  ASSERT_EQ(shipped.vehicle("leader")->coordination.hold_heading_band_rad, 0.3);
  GainSet rate_only = shipped;
  for (auto& v : rate_only.vehicles) {
    v.coordination.hold_axes = kHoldPosition;
    v.coordination.hold_heading_band_rad = 0;
  }
  const double plain = turned(rate_only, "rate_only"), held = turned(shipped, "heading_held");
  EXPECT_GT(plain, 0.5) << "the wind should turn a rate-only yaw loop";
  EXPECT_LT(held, 0.35);
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Determinism, TheSameScenarioAndSeedGiveABitIdenticalLog) {
  const Scenario s = testing::scenario("section54_circle");
  const GainSet& g = testing::loaded_gain_set("flight_test_2d");
  const RunSummary a = run_scenario(s, g, testing::run_dir("det_a"));
  const RunSummary b = run_scenario(s, g, testing::run_dir("det_b"));
  for (const std::string id : {"leader", "follower"}) {
    const std::string la = bytes_of(vehicle(a, id).log_file), lb = bytes_of(vehicle(b, id).log_file);
    EXPECT_GT(la.size(), 100000u);
    EXPECT_TRUE(la == lb) << id;
  }
  Scenario other = s;
  other.sil.seed = 2;
  const RunSummary c = run_scenario(other, g, testing::run_dir("det_c"));
  EXPECT_NE(bytes_of(vehicle(a, "follower").log_file), bytes_of(vehicle(c, "follower").log_file));  // the seed matters
}

}  // namespace
}  // namespace hfc::flight
