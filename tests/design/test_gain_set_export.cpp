// Gain sets, design side: export only what passes (each deliberately broken
// design refused with the right check named and no file written), the round
// trip design -> export -> load bit for bit, a digest stable across runs, and
// the engineer's commands (gains export | verify | show | diff).
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <set>
#include <span>

#include "command_runner.hpp"
#include "design/json_io.hpp"
#include "flight/gain_set_schema.hpp"
#include "flight/position_hold.hpp"
#include "flight_fixture.hpp"
#include "gain_set_fixture.hpp"
#include "synthesis/des/decision_table.hpp"

namespace hfc {
namespace {

namespace fs = std::filesystem;
using testing::flight_test_candidate;
using testing::flight_test_gain_set_spec;
using testing::fixed_time;

fs::path scratch(const std::string& name) { return testing::scratch("hfc_test_gain_set", name); }

const flight::ValidationItem* find_check(const std::vector<flight::ValidationItem>& checks, const std::string& prefix) {
  for (const auto& c : checks)
    if (c.check.rfind(prefix, 0) == 0) return &c;
  return nullptr;
}

TEST(GainSetExport, RoundTripIsBitIdentical) {
  const GainSetCandidate& c = flight_test_candidate();
  const fs::path out = scratch("roundtrip") / "gains.json";
  const ExportResult r = export_gain_set(flight_test_gain_set_spec(), c, out.string(), fixed_time());
  for (const auto& ch : r.checks) EXPECT_TRUE(ch.passed) << ch.check << ": " << ch.figure;
  ASSERT_TRUE(r.written);
  const flight::GainSetLoad load = flight::load_gain_set(out.string());
  ASSERT_TRUE(load) << load.error;
  const flight::GainSet& g = *load;
  EXPECT_EQ(g.digest, r.digest);
  ASSERT_EQ(g.vehicles.size(), 2u);
  for (const auto& v : g.vehicles) {
    ASSERT_EQ(v.subsystems.size(), c.subsystems.size());
    for (std::size_t k = 0; k < c.subsystems.size(); ++k) {
      // Exact equality on purpose: the file must carry the very doubles the design computed.
      EXPECT_TRUE((v.subsystems[k].F.array() == c.subsystems[k].F.array()).all()) << v.id << " " << c.subsystems[k].key;
      EXPECT_TRUE((v.subsystems[k].G.array() == c.subsystems[k].G.array()).all());
      EXPECT_TRUE((v.subsystems[k].K_p.array() == c.subsystems[k].K_p.array()).all());
      EXPECT_EQ(v.subsystems[k].gamma, c.subsystems[k].gamma);
      EXPECT_EQ(v.subsystems[k].gamma_star, c.subsystems[k].gamma_star);
      EXPECT_FALSE(v.subsystems[k].kp_override);
    }
  }
  const flight::VehicleGains* f = g.vehicle("follower");
  ASSERT_NE(f, nullptr);
  ASSERT_TRUE(f->formation.has_value());
  EXPECT_FALSE(g.vehicle("leader")->formation.has_value());
  const flight::FormationGains& fg = *f->formation;
  // Every feasible, validated entry of the design's table, bit for bit, at its cell and label.
  const auto& table = *c.formation->table;
  std::size_t seen = 0;
  for (std::size_t k = 0; k < table.entries.size(); ++k) {
    const auto& e = table.entries[k];
    const std::size_t cell = static_cast<std::size_t>((e.cell.ring - 1) * table.partition.sectors() + (e.cell.sector - 1));
    const int entry = fg.entry_of[cell * fg.labels.size() + static_cast<std::size_t>(e.label)];
    if (!e.feasible || !c.formation->verdicts[k].holds) {
      EXPECT_EQ(entry, -1);
      continue;
    }
    ASSERT_GE(entry, 0);
    ++seen;
    for (int m = 0; m < 4; ++m) {
      EXPECT_EQ(fg.values[(static_cast<std::size_t>(entry) * 4 + m) * 2], e.u[m].x());
      EXPECT_EQ(fg.values[(static_cast<std::size_t>(entry) * 4 + m) * 2 + 1], e.u[m].y());
    }
    EXPECT_EQ(fg.margin[static_cast<std::size_t>(entry)], e.margin);
  }
  EXPECT_EQ(seen, fg.margin.size());
  // The supervisor as the design's decision table.
  const des::DecisionTable t = des::decision_table(c.closed_loop);
  EXPECT_EQ(fg.supervisor.offset, t.offset);
  EXPECT_EQ(fg.supervisor.edge_event, t.edge_event);
  EXPECT_EQ(fg.supervisor.edge_next, t.edge_next);
  EXPECT_EQ(fg.supervisor.command, t.command);
  EXPECT_EQ(fg.tau_d_s, flight_test_gain_set_spec().tau_d_s);
  ASSERT_EQ(g.validation.size(), r.checks.size());
  for (std::size_t i = 0; i < r.checks.size(); ++i) EXPECT_EQ(g.validation[i].figure, r.checks[i].figure);
}

TEST(GainSetExport, DigestIsStableAcrossRunsAndIndependentOfTheCreationTime) {
  // A second, independent build of the same spec.
  const GainSetCandidate again = build_gain_set_candidate(flight_test_gain_set_spec());
  const std::string a = gain_set_document(flight_test_gain_set_spec(), flight_test_candidate(),
                                          check_gain_set_candidate(flight_test_candidate(), fixed_time()), fixed_time());
  const std::string b = gain_set_document(flight_test_gain_set_spec(), again, check_gain_set_candidate(again, fixed_time()),
                                          fixed_time("2027-06-30T12:00:00Z"));
  const auto la = flight::parse_gain_set(a, "a"), lb = flight::parse_gain_set(b, "b");
  ASSERT_TRUE(la) << la.error;
  ASSERT_TRUE(lb) << lb.error;
  EXPECT_EQ(la->digest, lb->digest);
  EXPECT_NE(la->created_utc, lb->created_utc);
  EXPECT_EQ(la->digest.size(), 64u);
}

// The design redone after a change to its spec (gates, gains, run lengths),
// with the exported gains following it.
void redesign(GainSetCandidate& c, const std::function<void(DesignSpec&)>& change) {
  change(c.design_spec);
  c.design = run_design(c.design_spec, c.model);
  for (std::size_t k = 0; k < c.subsystems.size(); ++k) c.subsystems[k].K_p = c.design_spec.subsystems[k].K_p;
}

struct BrokenDesign {
  std::string name;
  std::vector<std::string> failed_checks;  ///< each must be listed and failed (a check may be listed once per channel or loop)
  std::function<void(GainSetCandidate&)> breaks;
};

std::vector<BrokenDesign> broken_designs() {
  return {
      {"unstable_F", {"subsystem_2: inner loop A + B F Hurwitz"},
       [](GainSetCandidate& c) {
         auto& g = c.subsystems[1];
         g.F = 10 * g.B.transpose();  // positive feedback
         ASSERT_GT(spectral_abscissa(g.A + g.B * g.F), 0);
       }},
      {"kp_outside_box", {"subsystem_1: outer-loop K_p inside the ||G22|| guaranteed box"},
       [](GainSetCandidate& c) { c.subsystems[0].K_p = Eigen::Vector2d(3.0, 1.5); }},
      // K_p2 = 2 I: inside the stabilising set (0, 2.19) but at its edge: every margin and time-response gate fails.
      {"kp_at_the_edge",
       {"subsystem_2: gate min_gain_margin_db", "subsystem_2: gate min_phase_margin_deg", "subsystem_2: gate min_disk_margin",
        "subsystem_2: gate max_overshoot", "subsystem_2: gate min_damping_ratio"},
       [](GainSetCandidate& c) { redesign(c, [](DesignSpec& s) { s.subsystems[1].K_p = Eigen::Vector2d(2.0, 2.0); }); }},
      // A run too short to settle in: it used to report the run length and pass.
      {"never_settles", {"subsystem_1: gate settled_within_fraction"},
       [](GainSetCandidate& c) { redesign(c, [](DesignSpec& s) { s.subsystems[0].outer_duration_s = 2.0; }); }},
      // Gusts amplified: the spec asks for a ratio below 0.2, Subsystem 1 gives 0.27.
      {"gust_not_attenuated", {"subsystem_1: gate max_gust_attenuation"},
       [](GainSetCandidate& c) { redesign(c, [](DesignSpec& s) { s.gates.max_gust_attenuation = 0.2; }); }},
      {"infeasible_vertex_table", {"formation: vertex table"},
       [](GainSetCandidate& c) {
         FormationSpec f = *c.formation_spec;
         f.n_theta = 3;  // 120 degree sectors: C0 in ring 1 has no admissible vertex value
         attach_formation(c, f);
         ASSERT_FALSE(c.formation.has_value());
       }},
      // The model as the vehicle reads it lacks the role the stack reads V_xb in.
      {"model_without_a_role_the_stack_needs", {"airframe: the onboard stack can fly this model"},
       [](GainSetCandidate& c) {
         std::ifstream in(c.design_spec.model_file);
         std::string text((std::istreambuf_iterator<char>(in)), {});
         const std::string role = ", \"role\": \"u\"";
         for (auto p = text.find(role); p != std::string::npos; p = text.find(role)) text.erase(p, role.size());
         c.airframe = flight::parse_airframe(text, "no_u_role.json");
         ASSERT_TRUE(c.airframe) << c.airframe.error;
         EXPECT_NE(flight::check_airframe_fits_stack(*c.airframe).find("no_u_role.json: subsystem 1: output V_xb has no role"),
                   std::string::npos)
             << flight::check_airframe_fits_stack(*c.airframe);
       }},
      // A vertex value outside its own entry's blocked outer arc (R(1,1) C0 at its outer vertex on theta_1,
      // pointing out of ring 1): the blends into it leave the model, which the switch-blend check samples.
      {"blend_target_outside", {"formation: switch blends keep the blocked facets"},
       [](GainSetCandidate& c) {
         for (formation::CellLabelEntry& e : c.formation->table->entries)
           if (e.cell == formation::CellIndex{1, 1} && e.label == formation::ControlLabel::C0) e.u[1] = {0.6, 0};
       }},
      // The spec asks for ring 1 within 60 s of every start; the Section 5.4 set's bound is longer (from R(10,4)).
      {"ring_one_too_late", {"formation: time to ring 1 bounded"}, [](GainSetCandidate& c) { c.max_time_to_ring1_s = 60.0; }},
      {"uncontrollable_supervisor", {"supervisor: controllable"},
       [](GainSetCandidate& c) {
         // Drop a region the plant reaches by a detection (uncontrollable): the
         // supervisor would have to prevent what it cannot.
         std::vector<bool> keep(c.closed_loop.states(), true);
         for (int x = 0; x < c.closed_loop.states(); ++x)
           if (c.closed_loop.state_name(x).rfind("R(5,3)|", 0) == 0) keep[x] = false;
         c.closed_loop = des::restrict_to(c.closed_loop, keep);
       }},
  };
}

// One test over every broken design, so the candidate is built once (about
// 3.5 s) rather than once per case in its own process.
TEST(GainSetRefusal, EveryBrokenDesignNamesItsFailedChecksAndWritesNothing) {
  for (const BrokenDesign& broken : broken_designs()) {
    SCOPED_TRACE(broken.name);
    GainSetCandidate c = flight_test_candidate();
    broken.breaks(c);
    const fs::path out = scratch("refusal") / (broken.name + ".json");
    const ExportResult r = export_gain_set(flight_test_gain_set_spec(), c, out.string(), fixed_time());
    EXPECT_FALSE(r.written);
    EXPECT_FALSE(fs::exists(out));
    for (const std::string& failed : broken.failed_checks) {
      const flight::ValidationItem* ch = nullptr;
      for (const auto& x : r.checks)
        if (x.check.rfind(failed, 0) == 0 && (ch == nullptr || !x.passed)) ch = &x;
      ASSERT_NE(ch, nullptr) << failed;
      EXPECT_FALSE(ch->passed) << failed << ": " << ch->figure;
      EXPECT_FALSE(ch->figure.empty()) << failed;
    }
    // A failed gate is followed by the numbers that guide the next try.
    for (const auto& x : r.checks)
      if (!x.passed && x.check.find(": gate ") != std::string::npos) {
        EXPECT_NE(x.figure.find("next try: "), std::string::npos) << x.figure;
        EXPECT_NE(x.figure.find("gamma* = "), std::string::npos) << x.figure;
        EXPECT_NE(x.figure.find("k set "), std::string::npos) << x.figure;
        break;
      }
  }
}

// Theorem 9 against the abstraction (analysis/switch_blends.hpp): with the shipped Delta t = tau_d every
// 2-D start blends; with Delta t > tau_d the check judges the interrupted blends' closure and counts the
// starts the vehicle may cut, and still certifies the kept blends.
// The candidate's switch-blend check passes and its figure says each phrase.
void expect_switch_blends_pass_saying(const GainSetCandidate& c, const std::vector<std::string>& phrases) {
  const std::vector<flight::ValidationItem> checks = check_gain_set_candidate(c, fixed_time());
  const flight::ValidationItem* b = find_check(checks, "formation: switch blends keep the blocked facets (Theorem 9)");
  ASSERT_NE(b, nullptr);
  EXPECT_TRUE(b->passed) << b->figure;
  for (const std::string& p : phrases) EXPECT_NE(b->figure.find(p), std::string::npos) << p << " in " << b->figure;
}

TEST(GainSetExport, TheSwitchBlendsAreCertifiedAndTheirCutsCounted) {
  const GainSetCandidate& c = flight_test_candidate();
  ASSERT_LE(c.smoothing_s, c.tau_d_s);
  expect_switch_blends_pass_saying(c, {"1080 switches, 2200 shared-vertex starts (Delta t <= tau_d", "every start blends continuously"});
  GainSetCandidate slow = c;
  slow.smoothing_s = 2 * c.tau_d_s;
  expect_switch_blends_pass_saying(slow, {"(Delta t > tau_d: every value an interrupted blend can reach)", "starts take the new value at once"});
}

// Liveness with a time (analysis/reach_time.hpp): the Section 5.4 set reaches ring 1 from every start within
// the bound, whose worst path begins where the leader is in the way (R(4,4) holds (5, 15) m: the alarm).
TEST(GainSetExport, TheTimeToRingOneIsBoundedAndItsWorstPathNamed) {
  const std::vector<flight::ValidationItem> checks = check_gain_set_candidate(flight_test_candidate(), fixed_time());
  const flight::ValidationItem* b = find_check(checks, "formation: time to ring 1 bounded (abstraction)");
  ASSERT_NE(b, nullptr);
  EXPECT_TRUE(b->passed) << b->figure;
  for (const char* p : {"within 109.7 s from every start (worst from R(10,4): R(10,4) C > R(10,4) Ctheta+ > R(10,5) Cr- > R(9,5) Cr-", "leader R(4,4)",
                        "186 entries commanded on those paths"})
    EXPECT_NE(b->figure.find(p), std::string::npos) << p << " in " << b->figure;
  // interface.max_time_to_ring1_s: a limit above the bound passes and is named (below it: the broken design ring_one_too_late).
  GainSetCandidate limited = flight_test_candidate();
  limited.max_time_to_ring1_s = 110.0;
  const std::vector<flight::ValidationItem> limited_checks = check_gain_set_candidate(limited, fixed_time());
  const flight::ValidationItem* l = find_check(limited_checks, "formation: time to ring 1 bounded (abstraction)");
  ASSERT_NE(l, nullptr);
  EXPECT_TRUE(l->passed) << l->figure;
  EXPECT_NE(l->figure.find("; within the spec's max_time_to_ring1_s 110 s"), std::string::npos) << l->figure;
}

// The acceleration check covers the in-cell command rate; the switches' blends are not in it, and its figure
// says what Delta t they would need: a complete blend turns the same arc over Delta t, so its rate scales as
// 1 / Delta t and the Delta t needed does not depend on the one flown (halved here: the rate doubles).
TEST(GainSetExport, TheAccelerationCheckSaysWhatDeltaTTheSwitchesWouldNeed) {
  GainSetCandidate c = build_gain_set_candidate(load_gain_set_spec(testing::data_path("gainsets/flight_test_2d_accel.json")));
  auto needed = [&](double smoothing_s, double& rate) {
    c.smoothing_s = smoothing_s;
    const std::vector<flight::ValidationItem> checks = check_gain_set_candidate(c, fixed_time());
    const flight::ValidationItem* a = find_check(checks, "formation: in-cell command rate within the acceleration bound");
    EXPECT_NE(a, nullptr);
    if (!a) return -1.0;
    EXPECT_TRUE(a->passed) << a->figure;
    const std::string rate_is = "; not covered: at a switch a blend turns a vertex value at up to ", needs = "Delta t >= ";
    const auto at = a->figure.find(rate_is), dt = a->figure.find(needs);
    EXPECT_NE(at, std::string::npos) << a->figure;
    EXPECT_NE(dt, std::string::npos) << a->figure;
    if (at == std::string::npos || dt == std::string::npos) return -1.0;
    rate = std::stod(a->figure.substr(at + rate_is.size()));
    return std::stod(a->figure.substr(dt + needs.size()));
  };
  double rate_half = 0, rate_quarter = 0;
  const double at_half = needed(0.5, rate_half), at_quarter = needed(0.25, rate_quarter);
  EXPECT_GT(rate_half, 0.2);  // above the spec's 0.2 m/s^2: the switches exceed the bound
  EXPECT_GT(at_half, 0.5);    // so they would need more than the shipped Delta t
  EXPECT_NEAR(rate_quarter, 2 * rate_half, 2e-3 * rate_half);  // figures to four digits
  EXPECT_NEAR(at_quarter, at_half, 2e-3 * at_half);
}

// What a vehicle refuses against its own configuration, the export refuses too
// (it sealed 300 m/s commands and a zero offset before), naming the field.
TEST(GainSetRefusal, TheExportRefusesWhatTheVehicleWouldNamingTheField) {
  const GainSetCandidate c = flight_test_candidate();
  const std::pair<std::function<void(GainSetSpec&)>, std::string> cases[] = {
      {[](GainSetSpec& s) { s.coordination.circle_speed_m_s = 300; }, "/coordination/circle_speed: 300 m/s, beyond the envelope's 3.5 m/s"},
      {[](GainSetSpec& s) { s.vehicles.at(1).desired_offset_m.setZero(); }, "/formation/desired_offset: 0 m from the leader, this vehicle allows 2 to 100 m"},
      {[](GainSetSpec& s) { s.tau_d_s = 1e-12; }, "/formation/tau_d"},
  };
  int i = 0;
  for (const auto& [edit, expected] : cases) {
    GainSetSpec spec = flight_test_gain_set_spec();
    edit(spec);
    const fs::path out = scratch("refusal") / ("onboard_" + std::to_string(i++) + ".json");
    const ExportResult r = export_gain_set(spec, c, out.string(), fixed_time());
    EXPECT_FALSE(r.written) << expected;
    EXPECT_FALSE(fs::exists(out));
    ASSERT_FALSE(r.checks.empty());
    EXPECT_EQ(r.checks.back().check, "onboard: the vehicle's own configuration accepts the set");
    EXPECT_FALSE(r.checks.back().passed);
    EXPECT_NE(r.checks.back().figure.find(expected), std::string::npos) << r.checks.back().figure;
  }
}

// Position hold (docs/gain-set.md "coordination"): the export certifies the
// held loops twice (eigenvalues with Lyapunov, and the gain ray's pencils),
// writes the two members, and refuses a band whose correction leaves the
// envelope; a hold the candidate was not checked for is refused onboard.
// The steady wind the wedge's hold rejects without drag (design's
// position_hold_wind_authority, analysis/hold_wind.hpp) against flights: the
// leader alone on its 1 m/s line, no GPS error (its drag is not the wind's),
// a wind step at 30 s from each of four directions. Below the figure (0.9 W)
// nothing is dragged on either plant, the step's transient included (measured:
// none up to 2.0 m/s of W = 2.17 m/s); above it (1.2 W) the reference is
// dragged from some direction (measured: 22.6 m in 2.5 m/s east, linear).
TEST(PositionHold, TheSteadyWindTheHoldRejectsBoundsTheDragInFlight) {
  const GainSetCandidate c = build_gain_set_candidate(load_gain_set_spec(testing::data_path("gainsets/wedge_4_hold.json")));
  const analysis::HoldWindAuthority a = position_hold_wind_authority(c);
  ASSERT_TRUE(a.held_horizontal);
  EXPECT_EQ(a.band_m, c.coordination.hold_band_m);
  EXPECT_EQ(a.command_speed_m_s, c.coordination.velocity_command_m_s.head<2>().norm());
  ASSERT_GT(a.steady_wind_m_s, 0.5);
  ASSERT_LT(a.steady_wind_m_s, 10);
  flight::Scenario s = testing::scenario("wedge_4_line");
  s.vehicles.resize(1);  // the leader
  ASSERT_EQ(s.vehicles[0].id, "leader");
  s.obstacles.clear();
  s.sil.gps_sigma_m = 0, s.gps_common_sigma_m = 0;
  s.duration_s = 200;
  for (const flight::PlantKind plant : {flight::PlantKind::Linear, flight::PlantKind::Nonlinear}) {
    SCOPED_TRACE(flight::to_string(plant));
    s.plant = plant;
    for (const double share : {0.9, 1.2}) {
      double worst = 0;
      for (const Eigen::Vector3d& direction : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0, -1, 0)}) {
        s.sil.wind_steps = {{30, share * a.steady_wind_m_s * direction}};
        const flight::RunSummary run = flight::run_scenario(s, testing::loaded_gain_set("wedge_4_hold"), testing::run_dir("hold_wind"));
        ASSERT_EQ(run.vehicles.size(), 1u);
        EXPECT_EQ(run.vehicles[0].fault, flight::FaultCause::None);
        worst = std::max(worst, run.vehicles[0].hold_reference_drag_m);
      }
      std::printf("%s, %.1f x %.2f m/s: the largest drag %.3f m\n", flight::to_string(plant), share, a.steady_wind_m_s, worst);
      if (share < 1) EXPECT_EQ(worst, 0) << "dragged below the steady wind the hold rejects";
      else EXPECT_GT(worst, 1) << "above the figure no direction drags: the figure is not tight";
    }
  }
}

TEST(PositionHold, TheExportCertifiesTheHeldLoopsAndRefusesWhatLeavesTheEnvelope) {
  auto with_hold = [](std::uint8_t axes, double band, GainSetCandidate& c) {
    GainSetSpec spec = flight_test_gain_set_spec();
    spec.coordination.hold_axes = axes;
    spec.coordination.hold_band_m = band;
    c.coordination = spec.coordination;
    return spec;
  };
  // The position-hold check of an export's list (end() if it has none).
  auto hold_check = [](const ExportResult& x) {
    return std::find_if(x.checks.begin(), x.checks.end(), [](const auto& ch) { return ch.check == flight::kPositionHoldCheck; });
  };
  GainSetCandidate c = flight_test_candidate();
  const fs::path out = scratch("hold") / "xyz.json";
  const ExportResult r = export_gain_set(with_hold(flight::kHoldX | flight::kHoldY | flight::kHoldZ, 1, c), c, out.string(), fixed_time());
  ASSERT_TRUE(r.written);
  const auto check = hold_check(r);
  ASSERT_NE(check, r.checks.end());
  EXPECT_TRUE(check->passed);
  // Both subsystems hold: subsystem_1 its V_zb, subsystem_2 its V_xb and V_yb, each certified by both computations.
  for (const char* part : {"subsystem_1 (V_zb): max Re eig = ", "subsystem_2 (V_xb, V_yb): max Re eig = ", "Lyapunov X > 0", "with k in (0, "})
    EXPECT_NE(check->figure.find(part), std::string::npos) << part << " in " << check->figure;
  const flight::GainSet g = flight::load_gain_set(out.string()).get();
  for (const auto& v : g.vehicles) {
    EXPECT_EQ(v.coordination.hold_axes, flight::kHoldX | flight::kHoldY | flight::kHoldZ) << v.id;
    EXPECT_EQ(v.coordination.hold_band_m, 1) << v.id;
  }
  // K_p = 0.5 1/s: a 10 m band asks for 5 m/s, beyond the envelope's 3.5 m/s.
  const ExportResult wide = export_gain_set(with_hold(flight::kHoldZ, 10, c), c, (scratch("hold") / "wide.json").string(), fixed_time());
  EXPECT_FALSE(wide.written);
  const auto refused = hold_check(wide);
  ASSERT_NE(refused, wide.checks.end());
  EXPECT_FALSE(refused->passed);
  EXPECT_NE(refused->figure.find("not below the envelope's velocity_max 3.5 m/s"), std::string::npos) << refused->figure;
  // An emergency band (Emergency commands zero velocity): 6.9 m asks for 3.45 m/s, within; 7 m for 3.5 m/s, not below.
  for (const double emergency : {6.9, 7.0}) {
    SCOPED_TRACE(emergency);
    GainSetSpec s = with_hold(flight::kHoldX | flight::kHoldY | flight::kHoldZ, 1, c);
    s.coordination.emergency_hold_band_m = emergency;
    c.coordination = s.coordination;
    const fs::path file = scratch("hold") / "emergency.json";
    const ExportResult e = export_gain_set(s, c, file.string(), fixed_time());
    EXPECT_EQ(e.written, emergency < 7);
    const auto fig = hold_check(e);
    ASSERT_NE(fig, e.checks.end());
    EXPECT_NE(fig->figure.find("emergency band " + std::string(emergency < 7 ? "6.9" : "7") + " m: demand up to"), std::string::npos) << fig->figure;
    if (e.written) {
      const flight::GainSetLoad loaded = flight::load_gain_set(file.string());  // kept: a range-for over a temporary's member dangles
      for (const auto& v : loaded.get().vehicles) EXPECT_EQ(v.coordination.emergency_hold_band_m, 6.9) << v.id;
    }
  }
  c.coordination.emergency_hold_band_m = 0;
  // Heading hold with z: subsystem_1 closes both its outputs (pc's loop); the band's yaw-rate
  // demand (band x K_r) against the envelope's yaw_rate_max 0.2618 rad/s: 0.3 rad within, 10 rad not.
  for (const double heading_band : {0.3, 10.0}) {
    SCOPED_TRACE(heading_band);
    GainSetSpec s = with_hold(flight::kHoldZ | flight::kHoldHeading, 1, c);
    s.coordination.hold_heading_band_rad = heading_band;
    c.coordination = s.coordination;
    const fs::path file = scratch("hold") / "heading.json";
    const ExportResult e = export_gain_set(s, c, file.string(), fixed_time());
    EXPECT_EQ(e.written, heading_band < 1);
    const auto fig = hold_check(e);
    ASSERT_NE(fig, e.checks.end());
    EXPECT_NE(fig->figure.find("subsystem_1 (V_zb, omega_zb): max Re eig = "), std::string::npos) << fig->figure;
    EXPECT_NE(fig->figure.find("heading band " + std::string(heading_band < 1 ? "0.3" : "10") + " rad: yaw-rate demand up to"), std::string::npos)
        << fig->figure;
    if (e.written) {
      const flight::GainSetLoad loaded = flight::load_gain_set(file.string());
      for (const auto& v : loaded.get().vehicles) {
        EXPECT_EQ(v.coordination.hold_axes, flight::kHoldZ | flight::kHoldHeading) << v.id;
        EXPECT_EQ(v.coordination.hold_heading_band_rad, 0.3) << v.id;
      }
    } else {
      EXPECT_NE(fig->figure.find("not below the envelope's yaw_rate_max 0.2618"), std::string::npos) << fig->figure;
    }
  }
  c.coordination.hold_heading_band_rad = 0;
  // The spec asks for hold, the candidate was checked without it: the vehicle refuses the set.
  GainSetCandidate unchecked = flight_test_candidate();
  GainSetSpec spec = flight_test_gain_set_spec();
  spec.coordination.hold_axes = flight::kHoldZ;
  spec.coordination.hold_band_m = 1;
  const ExportResult onboard = export_gain_set(spec, unchecked, (scratch("hold") / "unchecked.json").string(), fixed_time());
  EXPECT_FALSE(onboard.written);
  ASSERT_FALSE(onboard.checks.empty());
  EXPECT_NE(onboard.checks.back().figure.find("position-hold loops Hurwitz (eigenvalues and Lyapunov agree)\" is missing"), std::string::npos)
      << onboard.checks.back().figure;
  // The spec's member, refused by name.
  io::json j = io::read_json_file(testing::data_path("gainsets/wedge_4_hold.json"));
  j["design"] = testing::data_path("helion/design_spec.json");
  j["formation"] = testing::data_path("formation/simulation_2d.json");
  j["coordination"]["position_hold"]["axes"] = "zy";
  const fs::path f = scratch("hold") / "bad_axes.json";
  std::ofstream(f) << j.dump(1);
  try {
    load_gain_set_spec(f.string());
    ADD_FAILURE() << "accepted axes zy";
  } catch (const DesignError& e) {
    EXPECT_NE(std::string(e.what()).find("/coordination/position_hold/axes"), std::string::npos) << e.what();
  }
  j["coordination"]["position_hold"]["axes"] = "xyzh";  // the heading without its band
  std::ofstream(f) << j.dump(1);
  try {
    load_gain_set_spec(f.string());
    ADD_FAILURE() << "accepted h without heading_band_rad";
  } catch (const DesignError& e) {
    EXPECT_NE(std::string(e.what()).find("/coordination/position_hold: missing required field \"heading_band_rad\""), std::string::npos) << e.what();
  }
}

// interface.shape (issue 18): the followers, in the order listed, take the
// shape's slots; exactly one of shape and desired_offset_m.
TEST(GainSetSpec, AShapeGivesEveryFollowerItsOwnSlot) {
  const GainSetSpec w = load_gain_set_spec(testing::data_path("gainsets/wedge_4.json"));
  ASSERT_TRUE(w.shape);
  const auto slots = formation::follower_offsets(*w.shape);
  ASSERT_EQ(slots.size(), 4u);
  std::size_t k = 0;
  for (const auto& v : w.vehicles) {
    if (v.role != "follower") continue;
    EXPECT_EQ(v.desired_offset_m.head<2>(), slots[k]) << v.id;
    EXPECT_EQ(v.desired_offset_m.z(), 0) << v.id;
    ++k;
  }
  EXPECT_EQ(k, 4u);
  const GainSetSpec one = load_gain_set_spec(testing::data_path("gainsets/flight_test_2d.json"));
  EXPECT_FALSE(one.shape);
  EXPECT_EQ(one.vehicles.at(1).desired_offset_m, Eigen::Vector3d(-5, -15, 0));
  EXPECT_FALSE(one.max_time_to_ring1_s);

  const io::json base = io::read_json_file(testing::data_path("gainsets/wedge_4.json"));
  const std::pair<std::function<void(io::json&)>, std::string> bad[] = {
      {[](io::json& j) { j["interface"]["desired_offset_m"] = {-5, -15, 0}; }, "/interface: needs exactly one of desired_offset_m and shape"},
      {[](io::json& j) { j["interface"].erase("shape"); }, "/interface: needs exactly one of desired_offset_m and shape"},
      {[](io::json& j) { j["interface"]["shape"]["followers"] = 3; }, "/interface/shape/followers: 3 followers, but 4 are declared"},
      {[](io::json& j) { j["interface"]["shape"]["kind"] = "diamond"; }, "/interface/shape/kind"},
      {[](io::json& j) { j["interface"]["shape"]["spacing_m"] = -30; }, "/interface/shape/spacing_m"},
      {[](io::json& j) { j["interface"]["max_time_to_ring1_s"] = -60; }, "/interface/max_time_to_ring1_s"},
  };
  int i = 0;
  for (const auto& [edit, expected] : bad) {
    io::json j = base;
    edit(j);
    j["design"] = testing::data_path("helion/design_spec.json");
    j["formation"] = testing::data_path("formation/simulation_2d.json");
    const fs::path f = scratch("shape") / ("bad_" + std::to_string(i++) + ".json");
    std::ofstream(f) << j.dump(1);
    try {
      load_gain_set_spec(f.string());
      ADD_FAILURE() << "accepted: " << expected;
    } catch (const DesignError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

TEST(GainSetExport, KpOverrideAcceptsAStableKpOutsideTheBoxAndRecordsIt) {
  GainSetCandidate c = flight_test_candidate();
  c.subsystems[1].K_p = Eigen::Vector2d(1.2, 1.2);  // outside the box, stable, within the vehicle's outer-loop gain limit (1.5 1/s)
  ExportOptions o = fixed_time();
  o.kp_override = true;
  const fs::path out = scratch("override") / "gains.json";
  const ExportResult r = export_gain_set(flight_test_gain_set_spec(), c, out.string(), o);
  const flight::ValidationItem* ch = find_check(r.checks, "subsystem_2: outer-loop K_p outside the box, accepted by override");
  ASSERT_NE(ch, nullptr);
  ASSERT_TRUE(ch->passed) << ch->figure;  // stable by eigenvalues
  ASSERT_TRUE(r.written);
  const auto load = flight::load_gain_set(out.string());
  ASSERT_TRUE(load) << load.error;
  EXPECT_TRUE(load->vehicles[0].subsystems[1].kp_override);
  EXPECT_FALSE(load->vehicles[0].subsystems[0].kp_override);
}

// A sealed figure the file's own formation does not give (a set resealed by hand with a shorter bound) is
// refused by gains verify, text and JSON: the re-derived bound is a second computation, not a reprint.
TEST(GainsCommand, VerifyRefusesASealedTimeToRingOneTheFileDoesNotGive) {
  const fs::path dir = scratch("rederive");
  const std::string good = std::string(HFC_TEST_GAINSET_DIR) + "/flight_test_2d.json", bad = (dir / "shorter.json").string();
  std::ifstream in(good);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  io::write_file_atomically(bad, testing::edit_and_reseal(text, [](nlohmann::json& d) {
    for (auto& c : d["content"]["validation"])
      if (c["check"] == "formation: time to ring 1 bounded (abstraction)") {
        std::string f = c["figure"].get<std::string>();
        f.replace(f.find("within 109.7 s"), 14, "within 59.7 s");
        c["figure"] = f;
      }
  }));
  const auto text_verdict = testing::run_command("gains verify " + bad);
  EXPECT_EQ(text_verdict.exit_code, 1) << text_verdict.output;
  EXPECT_NE(text_verdict.output.find("ACCEPTED"), std::string::npos);  // the loader's checks pass: the digest was resealed
  EXPECT_NE(text_verdict.output.find("within 109.737 s from every start (worst from R(10,4)); DISAGREES with the sealed figure"), std::string::npos)
      << text_verdict.output;
  EXPECT_NE(text_verdict.output.find("REFUSED: the time-to-ring-1 bound re-derived from this file disagrees"), std::string::npos);
  const auto json_verdict = testing::run_command("gains verify --json " + bad);
  EXPECT_EQ(json_verdict.exit_code, 1);
  const nlohmann::json j = nlohmann::json::parse(json_verdict.output);
  EXPECT_EQ(j["verdict"], "refused");
  EXPECT_EQ(j["rederived"]["agrees"], false);
  EXPECT_EQ(j["rederived"]["worst_start"], "R(10,4)");
  const auto good_json = testing::run_command("gains verify --json " + good);
  EXPECT_EQ(good_json.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(good_json.output)["rederived"]["agrees"], true);
}

// The follower's subsystem_1 F rows as the loader reads them.
std::size_t load_gain_set_rows(const std::string& file) {
  const auto load = flight::load_gain_set(file);
  return load ? static_cast<std::size_t>(load->vehicles[1].subsystems[0].F.rows()) : 0;
}

TEST(GainsCommand, ExportVerifyShowDiff) {
  const fs::path dir = scratch("cli");
  const std::string a = (dir / "a.json").string(), b = (dir / "b.json").string();
  const auto exported = testing::run_command("gains export --out " + a);
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  EXPECT_NE(exported.output.find("[pass] supervisor: controllable"), std::string::npos);
  EXPECT_NE(exported.output.find("wrote " + a), std::string::npos);

  const auto verified = testing::run_command("gains verify " + a);
  EXPECT_EQ(verified.exit_code, 0) << verified.output;
  EXPECT_NE(verified.output.find("ACCEPTED"), std::string::npos);
  EXPECT_NE(verified.output.find("[pass] formation: every cell/label the supervisor commands"), std::string::npos);

  // The time-to-ring-1 verdict re-derived from the file itself (design/gain_set_reach_time.hpp) agrees with the sealed one.
  EXPECT_NE(verified.output.find("re-derived from this file: time to ring 1 within 109.737 s from every start (worst from R(10,4)); agrees with the sealed figure"),
            std::string::npos)
      << verified.output;

  const auto shown = testing::run_command("gains show " + a);
  EXPECT_EQ(shown.exit_code, 0);
  EXPECT_NE(shown.output.find("subsystem_2: gamma"), std::string::npos) << shown.output;
  EXPECT_NE(shown.output.find("Ctheta+"), std::string::npos);
  EXPECT_NE(shown.output.find("supervisor: 760 states"), std::string::npos);  // 740 and 20 keep elements

  std::ifstream in(a);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  io::write_file_atomically(b, testing::edit_and_reseal(text, [](nlohmann::json& d) {
    auto& F = d["content"]["vehicles"][1]["subsystems"][0]["F"]["value"];
    F[0][0] = F[0][0].get<double>() * 1.1;
  }));
  const auto diff = testing::run_command("gains diff " + a + " " + b);
  EXPECT_EQ(diff.exit_code, 0) << diff.output;
  EXPECT_NE(diff.output.find("follower.subsystem_1.F(1,1)"), std::string::npos) << diff.output;
  // F(1,1) < 0, so 1.1 F(1,1) is a change of -10 % relative to |F(1,1)|.
  EXPECT_NE(diff.output.find("(-10 %)"), std::string::npos) << diff.output;
  EXPECT_NE(diff.output.find("1 gain entries differ"), std::string::npos) << diff.output;
  // The edit left the validation list alone; checks listed once per channel under one name are matched in order.
  EXPECT_NE(diff.output.find("validation figures:\n  none moved"), std::string::npos) << diff.output;
  // The whole tree: fields the typed diff used to skip (it printed "gains identical" for these).
  io::write_file_atomically(b, testing::edit_and_reseal(text, [](nlohmann::json& d) {
    auto& leader = d["content"]["vehicles"][0];
    leader["flight_envelope"]["altitude_min"]["value"] = 1.5;
    leader["subsystems"][1]["C"]["value"][0][1] = 0.25;
    leader["coordination"]["circle_radius"]["value"] = 12.0;
    d["content"]["vehicles"][1]["formation"]["desired_offset"]["value"][0] = -8.0;
  }));
  const auto whole = testing::run_command("gains diff " + a + " " + b);
  EXPECT_EQ(whole.exit_code, 0) << whole.output;
  for (const char* line : {"leader.flight_envelope.altitude_min: 0 -> 1.5", "leader.subsystem_2.C(1,2): 0 -> 0.25",
                           "leader.coordination.circle_radius: 10 -> 12 (+20 %)", "follower.formation.desired_offset(1): ",
                           "4 gain entries differ"})
    EXPECT_NE(whole.output.find(line), std::string::npos) << line << "\n" << whole.output;
  EXPECT_EQ(whole.output.find("gains identical"), std::string::npos);
  const auto same = testing::run_command("gains diff " + a + " " + a);
  EXPECT_NE(same.output.find("gains identical"), std::string::npos) << same.output;

  // The same for programs: --json (stdout alone) with the changes as fields.
  const auto whole_json = testing::run_command("gains diff " + a + " " + b + " --json 2>/dev/null #");
  ASSERT_EQ(whole_json.exit_code, 0) << whole_json.output;
  const nlohmann::json dj = nlohmann::json::parse(whole_json.output);
  EXPECT_EQ(dj["schema"], "hfc.gain_set_diff/1");
  EXPECT_EQ(dj["gains"].size(), 4u);
  EXPECT_FALSE(dj["gains_identical"].get<bool>());
  bool altitude = false;
  for (const auto& c : dj["gains"]) altitude |= c["path"] == "leader.flight_envelope.altitude_min" && c["change"].get<std::string>().rfind("0 -> 1.5", 0) == 0;
  EXPECT_TRUE(altitude) << dj.dump(1);
  EXPECT_TRUE(dj["validation"].empty());
  const auto same_json = testing::run_command("gains diff " + a + " " + a + " --json 2>/dev/null #");
  EXPECT_TRUE(nlohmann::json::parse(same_json.output)["gains_identical"].get<bool>());
  const auto shown_json = testing::run_command("gains show " + a + " --json 2>/dev/null #");
  ASSERT_EQ(shown_json.exit_code, 0) << shown_json.output;
  const nlohmann::json sj = nlohmann::json::parse(shown_json.output);
  EXPECT_EQ(sj["schema"], "hfc.gain_set_summary/1");
  ASSERT_EQ(sj["vehicles"].size(), 2u);
  EXPECT_TRUE(sj["vehicles"][0]["formation"].is_null());
  EXPECT_EQ(sj["vehicles"][1]["formation"]["supervisor"]["states"], 760);
  EXPECT_EQ(sj["vehicles"][1]["subsystems"][0]["F"].size(), load_gain_set_rows(a));
  // A refused file: the loader's verdict as JSON, exit 1.
  const std::string broken = (dir / "broken.json").string();
  io::write_file_atomically(broken, text.substr(0, text.size() / 2));
  const auto broken_json = testing::run_command("gains show " + broken + " --json 2>/dev/null #");
  EXPECT_EQ(broken_json.exit_code, 1);
  EXPECT_EQ(nlohmann::json::parse(broken_json.output)["verdict"], "refused") << broken_json.output;

  // Judged as the HeLion would judge it: bound to its airframe; a set edited to
  // another airframe's signals is refused with the field named, exit 1.
  const std::string model = testing::data_path("helion/model.json");
  const auto bound = testing::run_command("gains verify " + a + " --airframe " + model);
  EXPECT_EQ(bound.exit_code, 0) << bound.output;
  EXPECT_NE(bound.output.find("BOUND to airframe"), std::string::npos) << bound.output;
  EXPECT_NE(bound.output.find("designed on airframe \"NUS HeLion"), std::string::npos) << bound.output;
  io::write_file_atomically(b, testing::edit_and_reseal(text, [](nlohmann::json& d) {
    d["content"]["vehicles"][0]["subsystems"][1]["states"][7]["name"] = "b_lateral";
  }));
  const auto unbound = testing::run_command("gains verify " + b + " --airframe " + model);
  EXPECT_EQ(unbound.exit_code, 1) << unbound.output;
  EXPECT_NE(unbound.output.find("ACCEPTED"), std::string::npos) << unbound.output;  // it agrees with itself
  EXPECT_NE(unbound.output.find("REFUSED for this airframe: "), std::string::npos) << unbound.output;
  EXPECT_NE(unbound.output.find("/content/vehicles/0/subsystems/1/states/7/name: \"b_lateral\", the airframe has \"b_s\""),
            std::string::npos)
      << unbound.output;

  // For programs, the same verdicts as JSON (hfc.gain_set_verdict/1), the same exit codes.
  const auto bound_json = testing::run_command("gains verify --json " + a + " --airframe " + model);
  EXPECT_EQ(bound_json.exit_code, 0) << bound_json.output;
  const nlohmann::json bj = nlohmann::json::parse(bound_json.output);
  EXPECT_EQ(bj["schema"], "hfc.gain_set_verdict/1");
  EXPECT_EQ(bj["verdict"], "accepted");
  EXPECT_EQ(bj["binding"]["bound"], true);
  EXPECT_EQ(bj["vehicles"].size(), 2u);
  EXPECT_EQ(bj["vehicles"][0]["model_digest"].get<std::string>().size(), 64u);
  EXPECT_GT(bj["validation"].size(), 10u);
  for (const auto& c : bj["validation"]) EXPECT_TRUE(c["passed"].get<bool>()) << c;
  const auto unbound_json = testing::run_command("gains verify --json " + b + " --airframe " + model);
  EXPECT_EQ(unbound_json.exit_code, 1);
  const nlohmann::json uj = nlohmann::json::parse(unbound_json.output);
  EXPECT_EQ(uj["verdict"], "accepted");
  EXPECT_EQ(uj["binding"]["bound"], false);
  EXPECT_NE(uj["binding"]["reason"].get<std::string>().find("b_lateral"), std::string::npos) << uj;

  io::write_file_atomically(b, text.substr(0, text.size() / 2));
  const auto refused = testing::run_command("gains verify " + b);
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.output.find("REFUSED"), std::string::npos) << refused.output;
  const auto refused_json = testing::run_command("gains verify --json " + b);
  EXPECT_EQ(refused_json.exit_code, 1);
  const nlohmann::json rj = nlohmann::json::parse(refused_json.output);
  EXPECT_EQ(rj["verdict"], "refused");
  EXPECT_FALSE(rj["reason"].get<std::string>().empty());
  EXPECT_FALSE(rj.contains("digest"));
}

}  // namespace
}  // namespace hfc

namespace hfc {
namespace {

// The writer and the schema agree (flight/gain_set_schema.hpp, defined once):
// in exported documents of every shape (leader, polar follower, spherical
// follower, one coupled subsystem), every object carries exactly the keys of
// its schema list, the optional ones only where the schema says.
class SchemaWalk {
 public:
  void object(const io::json& o, const std::string& at, std::span<const char* const> keys, const std::set<std::string>& optional = {}) {
    ++objects;
    ASSERT_TRUE(o.is_object()) << at;
    std::set<std::string> want(keys.begin(), keys.end());
    for (const auto& [k, v] : o.items()) EXPECT_TRUE(want.count(k)) << at << "/" << k << ": written, but not in the schema";
    for (const std::string& k : want)
      if (!optional.count(k)) {
        EXPECT_TRUE(o.contains(k)) << at << "/" << k << ": in the schema, not written";
      }
  }
  template <class T, std::size_t N>
  void quantities(const io::json& o, const std::string& at, const std::array<flight::schema::Quantity<T>, N>& table) {
    for (const auto& q : table) {
      ASSERT_TRUE(o.contains(q.key)) << at << "/" << q.key;
      object(o[q.key], at + "/" + q.key, flight::schema::kQuantity);
      EXPECT_EQ(o[q.key]["unit"], q.unit) << at << "/" << q.key;
    }
  }
  void signals(const io::json& a, const std::string& at) {
    for (std::size_t i = 0; i < a.size(); ++i) object(a[i], at + "/" + std::to_string(i), flight::schema::kSignal, {"role"});
  }
  int objects = 0;
};

TEST(GainSetSchema, ExportedDocumentsCarryExactlyTheSchemasKeys) {
  namespace s = flight::schema;
  int followers = 0, spherical = 0;
  int held = 0;
  for (const std::string name : {"flight_test_2d", "formation_3d", "synthetic_coupled", "single_vehicle", "wedge_4_hold"}) {
    const io::json d = io::read_json_file(testing::exported_gain_set(name));
    SchemaWalk w;
    w.object(d, name, s::kDocument);
    w.object(d["digest"], name + "/digest", s::kDigest);
    const io::json& c = d["content"];
    w.object(c, name + "/content", s::kContent);
    for (std::size_t i = 0; i < c["validation"].size(); ++i) w.object(c["validation"][i], name + "/validation", s::kValidationItem);
    for (std::size_t i = 0; i < c["vehicles"].size(); ++i) {
      const io::json& v = c["vehicles"][i];
      const std::string at = name + "/vehicles/" + std::to_string(i);
      const bool follower = v["role"] == "follower";
      w.object(v, at, s::kVehicle, follower ? std::set<std::string>{} : std::set<std::string>{"formation"});
      if (!follower) {
        EXPECT_FALSE(v.contains("formation")) << at;
      }
      w.object(v["airframe"], at + "/airframe", s::kAirframe);
      w.object(v["flight_envelope"], at + "/flight_envelope", s::keys_of(s::kFlightEnvelope));
      w.quantities(v["flight_envelope"], at + "/flight_envelope", s::kFlightEnvelope);
      static constexpr auto coordination_keys = [] {
        std::array<const char*, s::kCoordination.size() + 4> k{};
        for (std::size_t j = 0; j < s::kCoordination.size(); ++j) k[j] = s::kCoordination[j].key;
        k[s::kCoordination.size()] = s::kVelocityCommand;
        k[s::kCoordination.size() + 1] = s::kHoldBand.key;
        k[s::kCoordination.size() + 2] = s::kHoldAxes;
        k.back() = s::kEmergencyHoldBand.key;
        return k;
      }();
      // Position hold's two members: written only when on, and then both; the emergency band only with them.
      w.object(v["coordination"], at + "/coordination", coordination_keys, {s::kHoldBand.key, s::kHoldAxes, s::kEmergencyHoldBand.key});
      EXPECT_EQ(v["coordination"].contains(s::kHoldBand.key), v["coordination"].contains(s::kHoldAxes)) << at;
      if (v["coordination"].contains(s::kEmergencyHoldBand.key)) {
        EXPECT_TRUE(v["coordination"].contains(s::kHoldAxes)) << at;
      }
      held += v["coordination"].contains(s::kHoldAxes);
      w.quantities(v["coordination"], at + "/coordination", s::kCoordination);
      for (std::size_t k = 0; k < v["subsystems"].size(); ++k) {
        const io::json& sub = v["subsystems"][k];
        const std::string as = at + "/subsystems/" + std::to_string(k);
        w.object(sub, as, s::kSubsystem);
        for (const char* sig : {"states", "inputs", "outputs"}) w.signals(sub[sig], as + "/" + sig);
      }
      if (!follower) continue;
      ++followers;
      const io::json& f = v["formation"];
      w.object(f, at + "/formation", s::kFormation);
      const bool sph = f["partition"]["kind"] == "spherical";
      spherical += sph;
      w.object(f["partition"], at + "/formation/partition", s::kPartition, sph ? std::set<std::string>{} : std::set<std::string>{"n_phi"});
      if (!sph) {
        EXPECT_FALSE(f["partition"].contains("n_phi"));
      }
      w.object(f["velocity_bound"], at + "/formation/velocity_bound", s::kVelocityBound);
      w.object(f["vertex_table"], at + "/formation/vertex_table", s::kVertexTable);
      w.object(f["vertex_table"]["values"], at + "/formation/vertex_table/values", s::kPackedArray);
      w.object(f["vertex_table"]["margin"], at + "/formation/vertex_table/margin", s::kPackedArray);
      w.object(f["supervisor"], at + "/formation/supervisor", s::kSupervisor);
      std::set<std::string> kinds;
      for (const io::json& e : f["supervisor"]["events"]) {
        const std::string kind = e["kind"];
        kinds.insert(kind);
        if (kind == "command") w.object(e, at + "/formation/supervisor/events", s::kCommandEvent);
        else if (kind == "alarm") w.object(e, at + "/formation/supervisor/events", s::kAlarmEvent);
        else if (kind == "detection") w.object(e, at + "/formation/supervisor/events", s::kDetectionEvent);
        else ADD_FAILURE() << at << ": event kind " << kind << " is not in the schema";
      }
      EXPECT_EQ(kinds.size(), 3u) << at;  // every event kind occurs
    }
    EXPECT_GT(w.objects, 40) << name;
  }
  EXPECT_GE(followers, 2);
  EXPECT_EQ(spherical, 1);
  EXPECT_EQ(held, 5);  // wedge_4_hold: its five vehicles
}

}  // namespace
}  // namespace hfc
