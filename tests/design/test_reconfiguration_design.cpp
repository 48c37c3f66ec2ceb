// `hfc-design reconfigure` (design/reconfiguration_design.hpp, docs/des.md
// "Reconfiguration"): the shipped wedge -> line abreast plan, its missions as
// shipped, flown on both plants against what the plan assumed, and the
// refusals (a column whose paths cannot keep the clearance, a step that leaves
// the horizon, a formation without a flight binding); and the same switch
// flown on ring 1, certified for followers out of step.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "command_runner.hpp"
#include "design/gain_set_export.hpp"
#include "design/json_io.hpp"
#include "design/obstacle_certificate.hpp"
#include "synthesis/state_space.hpp"
#include "design/reconfiguration_design.hpp"
#include "flight/telemetry_log.hpp"
#include "flight_fixture.hpp"

namespace hfc {
namespace {

using testing::CommandResult;
using testing::run_command;

const std::string kSpec = "reconfiguration/wedge_4_line_abreast.json";
const std::string kOnRing1 = "reconfiguration/wedge_4_line_abreast_on_ring1.json";
const std::string kObstacle = "reconfiguration/wedge_4_obstacle.json";

// Provenance: the shipped missions data/missions/DIR/ID.json are what the
// command writes for SPEC, field for field (the description names the spec by
// the path it was run with).
void expect_shipped_missions(const ReconfigurationReport& r, const std::string& spec, const std::string& dir) {
  ASSERT_EQ(r.missions.size(), r.spec.followers.flight->ids.size());
  for (std::size_t k = 0; k < r.missions.size(); ++k) {
    const std::string id = r.spec.followers.flight->ids[k];
    const io::json shipped = io::read_json_file(testing::data_path("missions/" + dir + "/" + id + ".json"));
    io::json planned = r.missions[k];
    planned["description"] = shipped["description"];
    EXPECT_EQ(shipped, planned) << id << ": regenerate with hfc-design reconfigure data/" << spec << " --out data/missions/" << dir;
  }
}

// Flies a shipped scenario on one plant and expects every vehicle pair to keep
// the scenario's separation.
flight::RunSummary fly_separated(const std::string& scenario, const char* gain_set, flight::PlantKind plant) {
  flight::Scenario s = testing::scenario(scenario);
  s.plant = plant;
  flight::RunSummary r = flight::run_scenario(s, testing::loaded_gain_set(gain_set), testing::run_dir(scenario + "_" + flight::to_string(plant)));
  EXPECT_EQ(r.separation_violations(), 0);
  for (const auto& p : r.pairs) EXPECT_GE(p.min_true_separation_m, s.separation_m) << p.a << "-" << p.b;
  return r;
}

// A copy of a shipped scenario (its files named by absolute path) with other
// obstacles, written to a scratch folder; returns its path.
std::string scenario_with_obstacles(const std::string& name, const io::json& obstacles) {
  const std::string from = testing::data_path("scenarios/" + name + ".json");
  io::json j = io::read_json_file(from);
  j["model"] = io::resolve_path(from, j["model"].get<std::string>());
  for (auto& v : j["vehicles"])
    if (v.contains("mission")) v["mission"] = io::resolve_path(from, v["mission"].get<std::string>());
  j["obstacles"] = obstacles;
  const std::filesystem::path file = testing::scratch("reconfigure", "obstacles") / (name + "_" + std::to_string(obstacles.dump().size()) + ".json");
  std::ofstream(file) << j.dump(1);
  return file.string();
}

// The wedge's obstacle scenario with `obstacles`, its followers flying the plain
// formation mission (a formation keeping its slots: hfc-design followers --obstacles).
std::string formation_scenario_with_obstacles(const std::string& name, const io::json& obstacles) {
  io::json j = io::read_json_file(scenario_with_obstacles("wedge_4_obstacle", obstacles));
  for (auto& v : j["vehicles"])
    if (v["id"] != "leader") v["mission"] = testing::data_path("missions/follower_formation.json");
  const std::string file = (testing::scratch("reconfigure", "obstacles") / (name + ".json")).string();
  std::ofstream(file) << j.dump(1);
  return file;
}

// The obstacle certificate's tubes against a flight, tick by tick, from the
// logs: the leader's true position within leader_true_m of its nominal track
// and its estimate within leader_estimate_m; every follower's true position in
// the tube of a stage whose window holds the tick; and, in formation, its
// estimate relative to the leader's state as received within the stage's
// cells (stage_reach_m) plus the detection band and v_max tau_d: the
// certificate's timing of the stages, with no GPS margin to hide in. The
// leader's measured hold drag widens every tube (the certificate's
// assumption: at most its tolerance, checked where it is certified); every
// measured obstacle clearance is at least the certified one less that drag.
void expect_inside_the_certificates_tubes(const flight::RunSummary& run, const ObstacleCertificate& c, const FlightBinding& b) {
  const auto leader = std::find_if(run.vehicles.begin(), run.vehicles.end(), [&](const auto& v) { return std::find(b.ids.begin(), b.ids.end(), v.id) == b.ids.end(); });
  const bool flying_leader = std::any_of(c.entries.begin(), c.entries.end(), [](const auto& e) { return e.stage < 0; });  // none for a virtual one
  ASSERT_EQ(leader != run.vehicles.end(), flying_leader);
  const double drag = flying_leader ? leader->hold_reference_drag_m : 0;
  std::printf("the leader's hold reference dragged at most %.2f m (tolerated: %.2f m)\n", drag, c.leader_drag_tolerance_m);
  if (c.certified) EXPECT_LE(drag, c.leader_drag_tolerance_m) << "the certificate's assumption";
  for (const auto& cl : run.clearances)
    for (const auto& e : c.entries)
      if (e.vehicle == cl.vehicle && e.obstacle == cl.obstacle) EXPECT_GE(cl.min_clearance_m, e.clearance.closed_m - drag) << cl.vehicle;
  for (const flight::VehicleRunSummary& v : run.vehicles) {
    const flight::TelemetryRead log = flight::read_telemetry(v.log_file);
    ASSERT_TRUE(log.error.empty()) << log.error;
    const std::size_t t = testing::column(log, "t"), ex = testing::column(log, "est_x"), ey = testing::column(log, "est_y"),
                      tx = testing::column(log, "true_x"), ty = testing::column(log, "true_y"), fa = testing::column(log, "formation_active"),
                      lx = testing::column(log, "leader_x"), ly = testing::column(log, "leader_y");
    const auto it = std::find(b.ids.begin(), b.ids.end(), v.id);
    if (it == b.ids.end()) {  // the leader
      double worst_true = 0, worst_estimate = 0;
      for (const auto& x : log.samples) {
        const Eigen::Vector2d nominal = analysis::track_at(c.leader_track, x[t]);
        worst_true = std::max(worst_true, (Eigen::Vector2d(x[tx], x[ty]) - nominal).norm());
        worst_estimate = std::max(worst_estimate, (Eigen::Vector2d(x[ex], x[ey]) - nominal).norm());
      }
      EXPECT_LE(worst_true, c.margins.leader_true_m + drag);
      EXPECT_LE(worst_estimate, c.margins.leader_estimate_m + drag);
      std::printf("%s: true position at most %.2f m from its nominal track (certified %.2f m), estimate %.2f m (%.2f m)\n", v.id.c_str(), worst_true,
                  c.margins.leader_true_m, worst_estimate, c.margins.leader_estimate_m);
      continue;
    }
    const std::size_t k = static_cast<std::size_t>(it - b.ids.begin());
    const double cells_slack = b.detection_band_m + b.v_max_m_s * b.tau_d_s;
    double worst_true = 0, worst_cells = 0;  // the least tube's use, as a share of its radius
    long outside = 0, outside_cells = 0;
    for (const auto& x : log.samples) {
      const Eigen::Vector2d nominal = analysis::track_at(c.leader_track, x[t]);
      double use = INFINITY, use_cells = INFINITY;
      for (std::size_t s = 0; s < c.windows[k].size(); ++s) {
        const analysis::ClearanceWindow& w = c.windows[k][s];
        if (x[t] < w.from_s || x[t] > w.to_s) continue;
        use = std::min(use, (Eigen::Vector2d(x[tx], x[ty]) - nominal - w.offset_m).norm() / (w.reach_m + drag));
        if (x[fa] > 0.5)
          use_cells = std::min(use_cells, (Eigen::Vector2d(x[ex] - x[lx], x[ey] - x[ly]) - w.offset_m).norm() / (w.reach_m - c.margins.follower_m + cells_slack));
      }
      outside += !(use <= 1);
      worst_true = std::max(worst_true, use);
      if (x[fa] > 0.5) outside_cells += !(use_cells <= 1), worst_cells = std::max(worst_cells, use_cells);
    }
    EXPECT_EQ(outside, 0) << v.id << ": ticks outside every tube whose window holds them";
    EXPECT_EQ(outside_cells, 0) << v.id << ": ticks in formation whose estimate lies outside every stage's cells whose window holds them";
    std::printf("%s: at most %.0f %% of its tube's radius (true), %.0f %% of its stage's cells + band (estimate)\n", v.id.c_str(), 100 * worst_true,
                100 * worst_cells);
  }
}

// The shipped plan, planned and certified once for the tests here (4 s).
const ReconfigurationReport& shipped_plan() {
  static const ReconfigurationReport r = run_reconfiguration_design(load_reconfiguration_spec(testing::data_path(kSpec)));
  return r;
}

TEST(ReconfigureCommand, TheShippedMissionsAreThePlansAndItsPathsKeepTheClearance) {
  const ReconfigurationReport& r = shipped_plan();
  // 3 m separation + 2 (ring 1, 4 m, + the wedge's u, 5.29 m): docs/des.md.
  EXPECT_NEAR(r.clearance_m, 3 + 2 * (4 + r.spec.followers.problem.position_uncertainty_m), 1e-12);
  EXPECT_GE(r.plan.least_pair_distance_m, r.clearance_m);
  EXPECT_GE(r.plan.least_leader_distance_m, r.clearance_m);
  EXPECT_LT(r.horizon_need_m, 20);
  // Every step certified: the own supervisors, started within ring 1 + band + v_max tau_d of the previous slots.
  EXPECT_TRUE(r.certified);
  ASSERT_EQ(r.step_verdicts.size(), static_cast<std::size_t>(r.plan.steps) + 1);  // step 0: the formation before the first move
  EXPECT_EQ(r.step_verdicts.front().step, 0);
  for (const auto& v : r.step_verdicts) {
    EXPECT_TRUE(v.separated) << "step " << v.step << ": " << v.witness;
    EXPECT_GT(v.pairs, 0) << "step " << v.step << ": no interacting pair judged";
    EXPECT_GT(v.product_states, 0u);
  }
  ASSERT_EQ(r.missions.size(), 4u);
  expect_shipped_missions(r, kSpec, "wedge_4_line_abreast");
  const CommandResult j = run_command("reconfigure " + testing::data_path(kSpec) + " --json 2>/dev/null #");  // progress on stderr
  ASSERT_EQ(j.exit_code, 0) << j.output;
  const io::json v = io::json::parse(j.output);
  EXPECT_EQ(v["schema"], "hfc.reconfiguration_plan/1");
  EXPECT_EQ(v["certified"], true);
  ASSERT_EQ(v["step_verdicts"].size(), r.step_verdicts.size());
  EXPECT_EQ(v["steps"], r.plan.steps);
  EXPECT_NEAR(v["sampled"]["least_pair_distance_m"].get<double>(), r.plan.least_pair_distance_m, 0.2);
  // On time, the steps' start assumption bounded for the abstraction's runs: every follower reaches ring 1 of
  // each step's slot within its 15 s (13.6 s: f1 from R(3,11) at step 0, and from a 4.71 m step's start set).
  ASSERT_TRUE(r.reach_barrier.judged);
  ASSERT_EQ(r.reach_barrier.stage_bound_s.size(), r.stages.size());
  EXPECT_TRUE(r.reach_barrier.every_stage) << r.reach_barrier.first_late;
  for (const double b : r.reach_barrier.stage_bound_s) EXPECT_LE(b, r.spec.step_s);
  EXPECT_EQ(v["reach_barrier"]["every_stage"], true);
  EXPECT_NE(v["assumes"].get<std::string>().find("within the time its task gives it"), std::string::npos);
  // Steps 10 s apart leave less than the bound: the first step that may begin unformed is named, and the
  // assumption is then only measured (the plan's own verdicts do not change).
  io::json fast = io::read_json_file(testing::data_path(kSpec));
  fast["step_s"] = 10;
  fast["followers"] = testing::data_path("formation/wedge_4_flight.json");
  const std::string file = (testing::scratch("reconfigure", "fast_steps") / "spec.json").string();
  std::ofstream(file) << fast.dump();
  const ReconfigurationReport f = run_reconfiguration_design(load_reconfiguration_spec(file));
  EXPECT_TRUE(f.certified);
  EXPECT_FALSE(f.reach_barrier.every_stage);
  EXPECT_EQ(f.reach_barrier.first_late.rfind("step 1: ", 0), 0u) << f.reach_barrier.first_late;
  EXPECT_NE(to_text(f).find("not within its task: step 1: "), std::string::npos) << to_text(f);
  EXPECT_EQ(to_json(f)["assumes"].get<std::string>().find("within the time its task gives it"), std::string::npos);
}

// Flown on both plants: every vehicle pair above the scenario's 3 m, no fault,
// and what the plan assumed of the flight holds: each step begins with the
// follower's estimate within ring 1 + band + v_max tau_d of its previous slot
// (the certificate's starts), and each follower stays within ring 1's radius +
// u of its straight path (the paths' clearance; leader's frame, true positions).
TEST(ReconfigureCommand, TheWedgeReformsAsALineAbreastWithinThePlansAssumptions) {
  const ReconfigurationReport& plan = shipped_plan();
  const double allowed = plan.spec.followers.problem.partition.r(2) + plan.spec.followers.problem.position_uncertainty_m;
  const flight::GainSet& g = testing::loaded_gain_set("wedge_4");
  for (const flight::PlantKind plant : {flight::PlantKind::Linear, flight::PlantKind::Nonlinear}) {
    SCOPED_TRACE(flight::to_string(plant));
    flight::Scenario s = testing::scenario("wedge_4_line_abreast");
    s.plant = plant;
    const flight::RunSummary r = flight::run_scenario(s, g, testing::run_dir(std::string("reconfigure_") + flight::to_string(plant)));
    ASSERT_EQ(r.pairs.size(), 10u);
    EXPECT_EQ(r.separation_violations(), 0);
    for (const auto& p : r.pairs) EXPECT_GE(p.min_true_separation_m, s.separation_m) << p.a << "-" << p.b;
    const flight::TelemetryRead leader = flight::read_telemetry(r.vehicles[0].log_file);
    ASSERT_TRUE(leader.error.empty()) << leader.error;
    for (std::size_t k = 0; k < 4; ++k) {
      const flight::VehicleRunSummary& f = r.vehicles[k + 1];
      SCOPED_TRACE(f.id);
      EXPECT_EQ(f.fault, flight::FaultCause::None) << flight::to_string(f.fault);
      EXPECT_EQ(f.invariant_violation_ticks, 0);
      ASSERT_EQ(f.reconfigurations.size(), static_cast<std::size_t>(plan.plan.steps));
      for (const auto& c : f.reconfigurations) {
        EXPECT_GE(c.time_to_ring1_s, 0) << "the step at " << c.t_s << " s never reached ring 1";
        EXPECT_LT(c.time_to_ring1_s, plan.spec.step_s) << "the step at " << c.t_s << " s reached ring 1 after the next began";
      }
      const Eigen::Vector2d to = plan.to[static_cast<std::size_t>(plan.plan.slot_of[k])];
      EXPECT_NEAR((f.reconfigurations.back().offset_m.head<2>() - to).norm(), 0, 1e-12);
      const flight::TelemetryRead log = flight::read_telemetry(f.log_file);
      ASSERT_EQ(log.samples.size(), leader.samples.size());
      const std::size_t t = testing::column(log, "t"), x = testing::column(log, "true_x"), y = testing::column(log, "true_y");
      // The certificate's starts: the estimate's distance to the slot it leaves, at the tick before each step.
      const std::size_t distance = testing::column(log, "distance");
      const FlightBinding& fb = *plan.spec.followers.flight;
      const double start_radius = plan.spec.followers.problem.partition.r(2) + fb.detection_band_m + fb.v_max_m_s * fb.tau_d_s;
      for (const auto& c : f.reconfigurations) {
        const std::size_t before = static_cast<std::size_t>(std::llround(c.t_s * s.control_rate_hz)) - 1;
        ASSERT_LT(before, log.samples.size());
        EXPECT_LE(log.samples[before][distance], start_radius) << "the step at " << c.t_s << " s began outside the certificate's starts";
      }
      double worst = 0;
      for (std::size_t i = 0; i < log.samples.size(); ++i) {
        if (log.samples[i][t] < f.reconfigurations.front().t_s) continue;
        const Eigen::Vector2d rel(log.samples[i][x] - leader.samples[i][x], log.samples[i][y] - leader.samples[i][y]);
        worst = std::max(worst, formation::point_segment_distance(rel, plan.from[k], to));
      }
      EXPECT_LT(worst, allowed);
      std::printf("%s on the %s plant: %.2f m at most from its path (the plan allows %.2f m)\n", f.id.c_str(), flight::to_string(plant), worst, allowed);
    }
  }
}

// On ring 1 (17 s: the out-of-step combinations, twice): the formed wedge's
// plan judges every interacting pair of followers at every two different steps
// and is certified; its missions, as shipped, end every task but the last
// "until": "ring_1". From wedge_4_line_abreast.json's starts, 4.5 m towards
// the leader, the same switch on ring 1 is certified only because the first
// step comes after every follower has reached ring 1 (the reach barrier):
// stepping sooner, a follower still reaching its first slot (step 0) may meet
// a neighbour steps on.
TEST(ReconfigureCommand, OnRing1TheFormedWedgeIsCertifiedForFollowersOutOfStep) {
  const ReconfigurationReport r = run_reconfiguration_design(load_reconfiguration_spec(testing::data_path(kOnRing1)));
  EXPECT_EQ(r.spec.advance, ReconfigurationSpec::Advance::OnRing1);
  EXPECT_TRUE(r.certified);
  for (const auto& v : r.step_verdicts) EXPECT_TRUE(v.separated) << "step " << v.step << ": " << v.witness;
  const auto& x = r.out_of_step;
  EXPECT_TRUE(x.judged);
  EXPECT_TRUE(x.separated) << x.witness;
  const int stages = r.plan.steps + 1;
  EXPECT_EQ(x.combinations, 6 * stages * (stages - 1));  // 6 pairs of followers, every ordered pair of different stages
  EXPECT_GT(x.combinations - x.apart, 0);
  EXPECT_GT(x.product_states, 0u);
  ASSERT_EQ(r.missions.size(), 4u);
  expect_shipped_missions(r, kOnRing1, "wedge_4_line_abreast_on_ring1");
  for (std::size_t k = 0; k < 4; ++k) {
    const std::string id = r.spec.followers.flight->ids[k];
    const auto& tasks = r.missions[k]["tasks"];
    ASSERT_EQ(tasks.size(), static_cast<std::size_t>(r.plan.steps) + 1);
    for (std::size_t i = 0; i + 1 < tasks.size(); ++i) EXPECT_EQ(tasks[i].value("until", ""), "ring_1") << id << " task " << i;
    EXPECT_FALSE(tasks.back().contains("until"));
  }
  const io::json j = to_json(r);
  EXPECT_EQ(j["advance"], "on_ring_1");
  EXPECT_EQ(j["out_of_step"]["separated"], true);
  EXPECT_NE(to_text(r).find("and at every two steps"), std::string::npos);
  EXPECT_TRUE(r.reach_barrier.judged);
  EXPECT_TRUE(r.reach_barrier.holds) << r.reach_barrier.worst;
  EXPECT_EQ(j["reach_barrier"]["holds"], true);
  // From the unformed starts (4.5 m towards the leader): certified because no follower steps before the bound
  // on every follower's time to ring 1 from its starts (analysis/reach_time.hpp); with the first step before
  // that bound, refused with the cells and the steps named, exit 1, nothing written.
  const std::filesystem::path dir = testing::scratch("reconfigure", "on_ring1_unformed");
  io::json spec = io::read_json_file(testing::data_path(kOnRing1));
  spec["followers"] = testing::data_path("formation/wedge_4_flight.json");
  const std::string file = (dir / "spec.json").string();
  std::ofstream(file) << spec.dump();
  const ReconfigurationReport unformed = run_reconfiguration_design(load_reconfiguration_spec(file));
  EXPECT_TRUE(unformed.certified) << unformed.out_of_step.witness;
  EXPECT_NEAR(unformed.reach_barrier.bound_s, 13.6, 0.05);  // f1 from R(3,11), 6 m of start error around its start
  EXPECT_LE(unformed.reach_barrier.bound_s, spec["at_s"].get<double>());
  EXPECT_NE(to_text(unformed).find("before the first step at 20 s: step 0 judged formed out of step"), std::string::npos) << to_text(unformed);
  spec["at_s"] = 3;
  std::ofstream(file) << spec.dump();
  const CommandResult c = run_command("reconfigure " + file + " --out " + (dir / "missions").string());
  EXPECT_EQ(c.exit_code, 1) << c.output;
  EXPECT_NE(c.output.find("after the first step at 3 s: step 0 judged from the starts"), std::string::npos) << c.output;
  EXPECT_NE(c.output.find("out of step"), std::string::npos) << c.output;
  EXPECT_NE(c.output.find("at step 0, follower"), std::string::npos) << c.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "missions" / "f1.json"));
}

// Flown on both plants with position hold: every vehicle pair above 3 m, no
// fault, every step reached, and each step taken only in a tick whose
// estimate is in ring 1 of the slot left (the log's ring), so within the
// certificate's start radius, and never sooner than step_s after the last.
TEST(ReconfigureCommand, OnRing1EachFollowerStepsOnlyOnceItIsInRing1) {
  const ReconfigurationReport& plan = shipped_plan();  // the same steps and bounds as the ring-1 plan's
  const FlightBinding& fb = *plan.spec.followers.flight;
  const double start_radius = plan.spec.followers.problem.partition.r(2) + fb.detection_band_m + fb.v_max_m_s * fb.tau_d_s;
  const std::string name = "wedge_4_line_abreast_on_ring1";
  const flight::Scenario s = testing::scenario(name);
  for (const flight::PlantKind plant : {flight::PlantKind::Linear, flight::PlantKind::Nonlinear}) {
    SCOPED_TRACE(flight::to_string(plant));
    const flight::RunSummary r = fly_separated(name, "wedge_4_hold", plant);
    for (std::size_t k = 0; k < 4; ++k) {
      const flight::VehicleRunSummary& f = r.vehicles[k + 1];
      SCOPED_TRACE(f.id);
      EXPECT_EQ(f.fault, flight::FaultCause::None) << flight::to_string(f.fault);
      ASSERT_EQ(f.reconfigurations.size(), static_cast<std::size_t>(plan.plan.steps));
      const flight::TelemetryRead log = flight::read_telemetry(f.log_file);
      ASSERT_TRUE(log.error.empty()) << log.error;
      const std::size_t ring = testing::column(log, "ring"), distance = testing::column(log, "distance");
      double previous = s.vehicles[k + 1].start_mission_s + plan.spec.at_s - plan.spec.step_s;
      for (const auto& c : f.reconfigurations) {
        EXPECT_GE(c.time_to_ring1_s, 0) << "the step at " << c.t_s << " s never reached ring 1";
        EXPECT_GE(c.t_s, previous + plan.spec.step_s - 1e-9) << "a step before its least time";
        previous = c.t_s;
        const std::size_t tick = static_cast<std::size_t>(std::llround(c.t_s * s.control_rate_hz));
        ASSERT_LT(tick, log.samples.size());
        EXPECT_EQ(log.samples[tick][ring], 1) << "the step at " << c.t_s << " s was taken outside ring 1";
        EXPECT_LE(log.samples[tick][distance], start_radius) << "the step at " << c.t_s << " s";
      }
    }
  }
}

// The reach barrier flown: the shipped on-ring-1 scenario with the wedge's usual starts (4.5 m from each slot
// towards the leader, data/scenarios/wedge_4_line.json's) on the nonlinear plant: every follower is in ring 1
// of its first slot within the bound the certificate relies on (13.6 s, the abstraction's), so before the
// first step; then every step reached, no fault, every pair above 3 m.
TEST(ReconfigureCommand, OnRing1FromTheUnformedStartsEveryFollowerIsInRingOneBeforeTheFirstStep) {
  io::json spec = io::read_json_file(testing::data_path(kOnRing1));
  spec["followers"] = testing::data_path("formation/wedge_4_flight.json");
  const std::string file = (testing::scratch("reconfigure", "on_ring1_unformed_flown") / "spec.json").string();
  std::ofstream(file) << spec.dump();
  const ReconfigurationReport plan = run_reconfiguration_design(load_reconfiguration_spec(file));
  ASSERT_TRUE(plan.certified && plan.reach_barrier.holds);
  flight::Scenario s = testing::scenario("wedge_4_line_abreast_on_ring1");
  const flight::Scenario usual = testing::scenario("wedge_4_line");
  ASSERT_EQ(s.vehicles.size(), usual.vehicles.size());
  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    ASSERT_EQ(s.vehicles[k].id, usual.vehicles[k].id);
    s.vehicles[k].initial_position = usual.vehicles[k].initial_position;
  }
  const flight::RunSummary r = flight::run_scenario(s, testing::loaded_gain_set("wedge_4_hold"), testing::run_dir("wedge_4_on_ring1_unformed"));
  EXPECT_EQ(r.separation_violations(), 0);
  for (const auto& p : r.pairs) EXPECT_GE(p.min_true_separation_m, s.separation_m) << p.a << "-" << p.b;
  for (std::size_t k = 1; k < r.vehicles.size(); ++k) {
    const flight::VehicleRunSummary& f = r.vehicles[k];
    SCOPED_TRACE(f.id);
    EXPECT_EQ(f.fault, flight::FaultCause::None) << flight::to_string(f.fault);
    EXPECT_GE(f.time_to_ring1_s, 0);
    EXPECT_LE(f.time_to_ring1_s, plan.reach_barrier.bound_s);
    std::printf("%s: ring 1 after %.2f s (bound %.1f s), first step at %.2f s\n", f.id.c_str(), f.time_to_ring1_s, plan.reach_barrier.bound_s,
                f.reconfigurations.empty() ? -1.0 : f.reconfigurations.front().t_s);
    ASSERT_EQ(f.reconfigurations.size(), static_cast<std::size_t>(plan.plan.steps));
    EXPECT_GE(f.reconfigurations.front().t_s, s.vehicles[k].start_mission_s + plan.spec.at_s - 1e-9);
    for (const auto& c : f.reconfigurations) EXPECT_GE(c.time_to_ring1_s, 0) << "the step at " << c.t_s << " s never reached ring 1";
  }
}

// Breaking formation around a declared obstacle and re-forming
// (data/reconfiguration/wedge_4_obstacle.json, 43 s: 27 stages, out of step
// too): the wedge opens into the line abreast on ring 1, holds it 80 s, and
// steps back along the same paths; certified in and out of step, the shipped
// missions are the plan's. Flown on both plants: every vehicle 3 m clear of
// the mast and of every other, every step reached, the wedge re-formed. The
// plain formation mission runs f3 past the mast within 3 m (0.3 m measured).
TEST(ReconfigureCommand, TheWedgeBreaksAroundAnObstacleAndReforms) {
  const ReconfigurationReport r = run_reconfiguration_design(load_reconfiguration_spec(testing::data_path(kObstacle)));
  EXPECT_GT(r.spec.return_after_s, 0);
  const int stages = 2 * r.plan.steps + 1;  // there and back
  ASSERT_EQ(r.stages.size(), static_cast<std::size_t>(stages));
  ASSERT_EQ(r.step_verdicts.size(), static_cast<std::size_t>(stages));
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(r.stages.back()[k], r.from[k]);
    EXPECT_EQ(r.stages[static_cast<std::size_t>(r.plan.steps)][k], r.to[static_cast<std::size_t>(r.plan.slot_of[k])]);
    for (int s = 1; s < r.plan.steps; ++s)  // back along the same stages
      EXPECT_EQ(r.stages[static_cast<std::size_t>(stages - 1 - s)][k], r.stages[static_cast<std::size_t>(s)][k]);
  }
  EXPECT_TRUE(r.certified);
  EXPECT_TRUE(r.out_of_step.judged && r.out_of_step.separated) << r.out_of_step.witness;
  EXPECT_EQ(r.out_of_step.combinations, 6 * stages * (stages - 1));
  expect_shipped_missions(r, kObstacle, "wedge_4_obstacle");
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& tasks = r.missions[k]["tasks"];
    ASSERT_EQ(tasks.size(), static_cast<std::size_t>(stages));
    EXPECT_EQ(tasks[static_cast<std::size_t>(r.plan.steps)]["duration_s"].get<double>(), r.spec.return_after_s);  // the new shape held
  }
  // The obstacle certificate (docs/des.md "Obstacles"): not for this mast. Its
  // lanes pass 10 m from it, and the Section 5.4 GPS model's common error
  // alone (2.83 m) moves the whole formation, at 3 sigmas, up to 12.7 m off
  // the leader's nominal track, unseen in the relative positions (the
  // campaign's 23 of 100 samples below 3 m, docs/campaign.md).
  const ObstacleCertificate cert = certify_obstacle_clearance(r, testing::data_path("scenarios/wedge_4_obstacle.json"));
  EXPECT_FALSE(cert.certified);
  EXPECT_NEAR(cert.margins.gps_m, 3 * std::sqrt(2.0) * std::hypot(1.0, 2.83), 1e-9);  // the scenario's GPS, the binding's sigmas
  ASSERT_EQ(cert.entries.size(), 5u);
  ASSERT_EQ(cert.windows.size(), 4u);
  for (const auto& e : cert.entries) {
    EXPECT_EQ(e.clear, e.vehicle == "leader" || e.vehicle == "f2" || e.vehicle == "f4") << e.vehicle << " " << e.clearance.closed_m;
    EXPECT_EQ(e.clear, e.clearance.closed_m > 3);
  }
  // Beside the widest lane (80 m east) by 60 m, it is certified, and the missions with it.
  const std::string beside = scenario_with_obstacles("wedge_4_obstacle", io::json::array({{{"id", "mast"}, {"center_m", {260.0, 140.0}}, {"radius_m", 3.0}}}));
  const ObstacleCertificate clear = certify_obstacle_clearance(r, beside);
  EXPECT_TRUE(clear.certified);
  for (const auto& e : clear.entries) EXPECT_GE(e.clearance.closed_m, 3) << e.vehicle;
  // By hand: the leader passes 140 m from the mast's centre; the follower on the easternmost lane (the line
  // abreast's, held while the leader passes) 140 m less its lane's east, each less the radius and its reach.
  std::size_t east = 0;
  for (std::size_t k = 0; k < 4; ++k)
    if (r.stages[static_cast<std::size_t>(r.plan.steps)][k].y() > r.stages[static_cast<std::size_t>(r.plan.steps)][east].y()) east = k;
  const double lane = r.stages[static_cast<std::size_t>(r.plan.steps)][east].y();
  for (const auto& e : clear.entries) {
    if (e.vehicle == "leader") EXPECT_NEAR(e.clearance.closed_m, 140 - 3 - clear.margins.leader_true_m, 1e-9);
    if (e.vehicle == r.spec.followers.flight->ids[east]) {
      EXPECT_EQ(e.stage, r.plan.steps);
      EXPECT_NEAR(e.clearance.closed_m, 140 - lane - 3 - (r.stage_reach_m[static_cast<std::size_t>(r.plan.steps)][east] + clear.margins.follower_m), 1e-9);
    }
  }
  // The leader's mission comes with it: the scenario's, its hold drag limited to the tolerance.
  ASSERT_EQ(clear.leader_id, "leader");
  const flight::MissionLoad leader_mission = flight::parse_mission(clear.leader_mission.dump(), "leader.json");
  ASSERT_TRUE(leader_mission) << leader_mission.error;
  EXPECT_EQ(leader_mission->hold_drag_limit_m, clear.leader_drag_tolerance_m);
  EXPECT_GT(clear.leader_drag_tolerance_m, 10);
  // With the steady wind its hold rejects (tests/design/test_gain_set_export.cpp, PositionHold): below the 3 m/s flown next.
  EXPECT_EQ(clear.leader_hold_wind_m_s,
            position_hold_wind_authority(build_gain_set_candidate(load_gain_set_spec(testing::data_path("gainsets/wedge_4_hold.json")))).steady_wind_m_s);
  EXPECT_LT(clear.leader_hold_wind_m_s, 3);
  EXPECT_EQ(clear.scenario_wind_m_s, 0);
  EXPECT_EQ(to_text(clear).find("exceeds what the leader's hold rejects"), std::string::npos);
  const flight::Scenario flown = flight::load_scenario(beside).get();
  ASSERT_EQ(leader_mission->tasks.size(), flown.vehicles[0].mission.tasks.size());
  EXPECT_EQ(leader_mission->tasks[0].mode, flown.vehicles[0].mission.tasks[0].mode);
  EXPECT_TRUE(cert.leader_mission.is_null()) << "no leader mission from a refused certificate";
  {
    flight::Scenario sb = flown;
    sb.vehicles[0].mission = *leader_mission;
    const flight::RunSummary run = flight::run_scenario(sb, testing::loaded_gain_set("wedge_4_hold"), testing::run_dir("obstacle_beside"));
    EXPECT_EQ(run.obstacle_violations(), 0);
    SCOPED_TRACE("beside");
    // Calm, the GPS error drags the leader's hold a few metres, under the limit: no fault.
    EXPECT_EQ(run.vehicles[0].fault, flight::FaultCause::None);
    EXPECT_LT(run.vehicles[0].hold_reference_drag_m, clear.leader_drag_tolerance_m);
    expect_inside_the_certificates_tubes(run, clear, *r.spec.followers.flight);
  }
  {
    // A 3 m/s wind from the west from 30 s, beyond the hold's authority at the commanded 1 m/s: the leader's
    // drag reaches the limit within a minute (measured: 60.1 s, the mast at 260 s), it raises HoldDrag and holds
    // its position there, the drag then stops growing (measured: 0.015 m more), and nobody nears the mast.
    flight::Scenario windy = flown;
    windy.sil.wind_steps = {{30, Eigen::Vector3d(0, 3, 0)}};
    {  // the certificate of the windy scenario says so (the verdict is the same: the limit protects it)
      io::json j = io::read_json_file(beside);
      j["wind"] = {{"steps", io::json::array({{{"time_s", 30}, {"wind_m_s", {0, 3, 0}}}})}};
      const std::string windy_file = (testing::scratch("reconfigure", "obstacles") / "beside_windy.json").string();
      std::ofstream(windy_file) << j.dump(1);
      const ObstacleCertificate w = certify_obstacle_clearance(r, windy_file);
      EXPECT_EQ(w.certified, clear.certified);
      EXPECT_EQ(w.scenario_wind_m_s, 3);
      EXPECT_NE(to_text(w).find("the scenario's steady wind, 3.00 m/s, exceeds what the leader's hold rejects"), std::string::npos) << to_text(w);
    }
    windy.duration_s = 150;
    windy.vehicles[0].mission = *leader_mission;
    const flight::RunSummary run = flight::run_scenario(windy, testing::loaded_gain_set("wedge_4_hold"), testing::run_dir("obstacle_beside_wind"));
    SCOPED_TRACE("beside, windy");
    const flight::VehicleRunSummary& leader = run.vehicles[0];
    EXPECT_EQ(leader.fault, flight::FaultCause::HoldDrag);
    EXPECT_GT(leader.fault_time_s, 30);
    EXPECT_LT(leader.fault_time_s, 120);
    EXPECT_EQ(leader.final_phase, flight::SupervisionLayer::Phase::Emergency);
    EXPECT_GT(leader.hold_reference_drag_m, clear.leader_drag_tolerance_m);
    EXPECT_LT(leader.hold_reference_drag_m, clear.leader_drag_tolerance_m + 1);
    EXPECT_EQ(run.obstacle_violations(), 0);
  }
  const flight::Scenario s = testing::scenario("wedge_4_obstacle");
  for (const flight::PlantKind plant : {flight::PlantKind::Linear, flight::PlantKind::Nonlinear}) {
    SCOPED_TRACE(flight::to_string(plant));
    const flight::RunSummary run = fly_separated("wedge_4_obstacle", "wedge_4_hold", plant);
    expect_inside_the_certificates_tubes(run, cert, *r.spec.followers.flight);
    EXPECT_EQ(run.obstacle_violations(), 0);
    ASSERT_EQ(run.clearances.size(), 5u);
    for (const auto& c : run.clearances) EXPECT_GE(c.min_clearance_m, s.separation_m) << c.vehicle;
    for (std::size_t k = 0; k < 4; ++k) {
      const flight::VehicleRunSummary& f = run.vehicles[k + 1];
      EXPECT_EQ(f.fault, flight::FaultCause::None) << f.id;
      ASSERT_EQ(f.reconfigurations.size(), static_cast<std::size_t>(stages - 1)) << f.id;
      for (const auto& c : f.reconfigurations) EXPECT_GE(c.time_to_ring1_s, 0) << f.id << ": the step at " << c.t_s << " s never reached ring 1";
      EXPECT_NEAR((f.reconfigurations.back().offset_m.head<2>() - r.from[k]).norm(), 0, 1e-12) << f.id;
    }
  }
  // The control: the same scenario with the plain formation mission.
  flight::Scenario plain = testing::scenario("wedge_4_obstacle");
  const flight::MissionLoad formation = flight::load_mission(testing::data_path("missions/follower_formation.json"));
  ASSERT_TRUE(formation) << formation.error;
  for (std::size_t k = 1; k < plain.vehicles.size(); ++k) plain.vehicles[k].mission = *formation;
  const flight::RunSummary run = flight::run_scenario(plain, testing::loaded_gain_set("wedge_4_hold"), testing::run_dir("obstacle_wedge_plain"));
  EXPECT_GT(run.obstacle_violations(), 0);
  for (const auto& c : run.clearances)
    if (c.vehicle == "f3") { EXPECT_LT(c.min_clearance_m, plain.separation_m); }
  // The formation's own certificate (hfc-design followers --obstacles) refuses it, naming f3 among others;
  // the flight lies inside its tubes (one stage: the whole flight).
  const std::string plain_file =
      formation_scenario_with_obstacles("plain", io::read_json_file(testing::data_path("scenarios/wedge_4_obstacle.json"))["obstacles"]);
  const MultiFollowerReport formed = run_multi_follower_design(r.spec.followers);
  const ObstacleCertificate plain_cert = certify_obstacle_clearance(formed, plain_file);
  EXPECT_FALSE(plain_cert.certified);
  for (const auto& e : plain_cert.entries)
    if (e.vehicle == "f3") EXPECT_FALSE(e.clear);
  expect_inside_the_certificates_tubes(run, plain_cert, *r.spec.followers.flight);
  // Its shipped missions are not a formation keeping its slots: refused, naming the mission.
  try {
    certify_obstacle_clearance(formed, testing::data_path("scenarios/wedge_4_obstacle.json"));
    ADD_FAILURE() << "a reconfiguration's missions accepted as a formation's";
  } catch (const hfc::DesignError& e) {
    EXPECT_NE(std::string(e.what()).find("flies other than Formation at its gain set's slot"), std::string::npos) << e.what();
  }
}

// A formation about a virtual leader (it stands still at its initial position,
// exactly, and does not fly): no leader entry, no hold, no drag and no leader
// mission; each follower's clearance is, by hand, its slot's distance from the
// mast less the radius and its reach (the track stands still). A mast beside
// f3's slot is refused; one 40 m beyond f1 and f3 is certified, and flown (the
// nonlinear plant, 120 s) every follower stays inside its tube with its
// measured clearance at least the certified one.
TEST(ObstacleCertificate, AFormationAboutAVirtualLeaderIsJudgedWithoutALeaderEntryAndFliesInsideItsTubes) {
  const MultiFollowerReport formed = run_multi_follower_design(load_multi_follower_spec(testing::data_path("formation/wedge_4_formed_flight.json")));
  const FlightBinding& b = *formed.spec.flight;
  auto scenario = [&](const std::string& name, const Eigen::Vector2d& mast) {
    io::json j = io::read_json_file(
        scenario_with_obstacles("wedge_4_line_abreast_on_ring1", io::json::array({{{"id", "mast"}, {"center_m", {mast.x(), mast.y()}}, {"radius_m", 3.0}}})));
    for (auto& v : j["vehicles"]) {
      if (v["id"] == "leader") {
        v.erase("mission"), v.erase("start_mission_s");
        v["virtual_fixed"] = true;
      } else {
        v["mission"] = testing::data_path("missions/follower_formation.json");
      }
    }
    j["duration_s"] = 120;
    const std::string file = (testing::scratch("reconfigure", "obstacles") / (name + ".json")).string();
    std::ofstream(file) << j.dump(1);
    return file;
  };
  const Eigen::Vector2d leader_start(0, 0);  // the scenario's
  for (const bool beside_f3 : {true, false}) {
    SCOPED_TRACE(beside_f3 ? "beside f3" : "beyond");
    const Eigen::Vector2d mast = beside_f3 ? Eigen::Vector2d(-56.569, 80) : Eigen::Vector2d(0, 90);
    const std::string file = scenario(beside_f3 ? "virtual_beside_f3" : "virtual_beyond", mast);
    const ObstacleCertificate c = certify_obstacle_clearance(formed, file);
    EXPECT_EQ(c.certified, !beside_f3);
    EXPECT_EQ(c.margins.leader_entries, 0);
    EXPECT_EQ(c.margins.leader_true_m, 0);
    EXPECT_EQ(c.leader_hold_wind_m_s, 0);
    EXPECT_TRUE(c.leader_mission.is_null());
    EXPECT_EQ(write_leader_mission(c, testing::scratch("reconfigure", "virtual_out").string()), "");
    ASSERT_EQ(c.entries.size(), b.ids.size()) << "a follower entry each, none for the leader";
    for (std::size_t k = 0; k < b.ids.size(); ++k) {
      const auto& e = c.entries[k];
      EXPECT_EQ(e.vehicle, b.ids[k]);
      ASSERT_EQ(c.windows[k].size(), 1u);
      const double by_hand = (mast - leader_start - formed.spec.problem.offsets[k]).norm() - 3 - c.windows[k][0].reach_m;
      EXPECT_NEAR(e.clearance.closed_m, by_hand, 1e-9) << e.vehicle;
      EXPECT_EQ(e.clear, by_hand > 3) << e.vehicle;
      if (beside_f3 && e.vehicle == "f3") EXPECT_FALSE(e.clear);
    }
    EXPECT_NE(to_text(c).find(beside_f3 ? "NOT CERTIFIED" : "about a virtual leader"), std::string::npos) << to_text(c);
    if (beside_f3) continue;
    const flight::RunSummary run = flight::run_scenario(flight::load_scenario(file).get(), testing::loaded_gain_set("wedge_4_hold"), testing::run_dir("obstacle_virtual"));
    ASSERT_EQ(run.vehicles.size(), b.ids.size()) << "the virtual leader does not fly";
    EXPECT_EQ(run.obstacle_violations(), 0);
    for (const auto& v : run.vehicles) EXPECT_EQ(v.fault, flight::FaultCause::None) << v.id;
    expect_inside_the_certificates_tubes(run, c, b);
  }
}

// The command with --obstacles: the on-ring-1 switch (17 s) against a mast on
// f1's line-abreast lane is not certified, exit 1, the verdict in the JSON and
// no mission written; a scenario the certificate cannot judge is refused
// naming it (a leader whose gain set holds no position, followers flying
// other missions).
TEST(ReconfigureCommand, WithObstaclesTheVerdictGatesTheMissions) {
  const std::filesystem::path dir = testing::scratch("reconfigure", "obstacles_command");
  const std::string in_lane =
      scenario_with_obstacles("wedge_4_line_abreast_on_ring1", io::json::array({{{"id", "mast"}, {"center_m", {200.0, 40.0}}, {"radius_m", 3.0}}}));
  const CommandResult j = run_command("reconfigure " + testing::data_path(kOnRing1) + " --obstacles " + in_lane + " --json --out " +
                                      (dir / "missions").string() + " 2>/dev/null #");
  EXPECT_EQ(j.exit_code, 1) << j.output;
  const io::json plan = io::json::parse(j.output);
  EXPECT_FALSE(plan["certified"].get<bool>());
  EXPECT_FALSE(plan["obstacles"]["certified"].get<bool>());
  EXPECT_TRUE(plan["missions"].empty());
  EXPECT_FALSE(std::filesystem::exists(dir / "missions" / "f1.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "missions" / "leader.json"));
  bool f1_refused = false;
  for (const auto& e : plan["obstacles"]["entries"])
    if (e["vehicle"] == "f1") f1_refused = !e["clear"].get<bool>() && e["clearance_m"].get<double>() < 3;
  EXPECT_TRUE(f1_refused) << plan["obstacles"].dump(1);
  const CommandResult unheld = run_command("reconfigure " + testing::data_path(kSpec) + " --obstacles " + in_lane);
  EXPECT_NE(unheld.exit_code, 0);
  EXPECT_NE(unheld.output.find("is not the plan's"), std::string::npos) << unheld.output;
  const std::string own = scenario_with_obstacles("wedge_4_line_abreast", io::json::array({{{"id", "mast"}, {"center_m", {200.0, 40.0}}, {"radius_m", 3.0}}}));
  const CommandResult no_hold = run_command("reconfigure " + testing::data_path(kSpec) + " --obstacles " + own);
  EXPECT_NE(no_hold.exit_code, 0);
  EXPECT_NE(no_hold.output.find("holds no horizontal position"), std::string::npos) << no_hold.output;
  // A formation keeping its slots (hfc-design followers --obstacles --out): certified for a mast far east of
  // every lane, the leader's mission is written with its drag limit; refused for the shipped mast, nothing.
  const std::string formed = testing::data_path("formation/wedge_4_formed_flight.json");
  const std::string far = formation_scenario_with_obstacles("far", io::json::array({{{"id", "mast"}, {"center_m", {260.0, 200.0}}, {"radius_m", 3.0}}}));
  const CommandResult ok = run_command("followers " + formed + " --obstacles " + far + " --out " + (dir / "leader_ok").string() + " --json 2>/dev/null #");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const io::json verdict = io::json::parse(ok.output);
  ASSERT_TRUE(verdict["obstacles"]["certified"].get<bool>());
  EXPECT_EQ(verdict["leader_mission_file"], (dir / "leader_ok" / "leader.json").string());
  const flight::MissionLoad written = flight::load_mission((dir / "leader_ok" / "leader.json").string());
  ASSERT_TRUE(written) << written.error;
  EXPECT_EQ(written->hold_drag_limit_m, verdict["obstacles"]["leader_drag_tolerance_m"].get<double>());
  const std::string near = formation_scenario_with_obstacles("near", io::read_json_file(testing::data_path("scenarios/wedge_4_obstacle.json"))["obstacles"]);
  const CommandResult refused = run_command("followers " + formed + " --obstacles " + near + " --out " + (dir / "leader_refused").string());
  EXPECT_EQ(refused.exit_code, 1) << refused.output;
  EXPECT_NE(refused.output.find("no mission written"), std::string::npos) << refused.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "leader_refused" / "leader.json"));
  const CommandResult alone = run_command("followers " + formed + " --out " + (dir / "leader_alone").string());
  EXPECT_NE(alone.exit_code, 0);
  EXPECT_NE(alone.output.find("--out: only with --obstacles"), std::string::npos) << alone.output;
}

TEST(ReconfigureCommand, PlansThatCannotKeepTheirAssumptionsAreRefusedNamingTheField) {
  const std::filesystem::path dir = testing::scratch("reconfigure", "refusals");
  io::json spec = io::read_json_file(testing::data_path(kSpec));
  spec["followers"] = testing::data_path("formation/wedge_4_flight.json");
  auto refused = [&](const io::json& s, const std::string& expect) {
    const std::string file = (dir / "spec.json").string();
    std::ofstream(file) << s.dump();
    const CommandResult r = run_command("reconfigure " + file + " --out " + (dir / "missions").string());
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "missions" / "f1.json")) << "a refused plan wrote a mission";
  };
  io::json column = spec;
  column["to"] = {{"kind", "column"}, {"spacing_m", 20}};
  refused(column, "/to: reconfiguration: no assignment keeps the paths 21.575");
  io::json long_steps = spec;
  long_steps["step_max_m"] = 12;
  refused(long_steps, "/step_max_m: a step of");
  io::json unbound = spec;
  unbound["followers"] = testing::data_path("formation/column_8.json");
  refused(unbound, "/followers: ");
  // Not certified: 25 m apart in 8 m steps, a step's own supervisors may bring followers 1 and 3 too close; the
  // verdict names the cells, exit 1, and no mission is written.
  io::json close = spec;
  close["to"]["spacing_m"] = 25;
  close["step_max_m"] = 8;
  refused(close, "NOT kept apart: R(");
  io::json typo = spec;
  typo["step_secs"] = 3;
  refused(typo, "step_secs");
  io::json back = spec;
  back["return_after_s"] = -80;
  refused(back, "/return_after_s");
  io::json advance = spec;
  advance["advance"] = "on_ring_2";
  refused(advance, "/advance: expected \"on_time\" or \"on_ring_1\"");
  // A mission that cannot be written (f3.json is a folder there): none is left behind.
  const std::filesystem::path blocked = dir / "blocked";
  std::filesystem::create_directories(blocked / "f3.json");
  const CommandResult r = run_command("reconfigure " + testing::data_path(kSpec) + " --out " + blocked.string());
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("f3.json"), std::string::npos) << r.output;
  for (const char* id : {"f1", "f2", "f4"}) EXPECT_FALSE(std::filesystem::exists(blocked / (std::string(id) + ".json"))) << id;
}

}  // namespace
}  // namespace hfc
