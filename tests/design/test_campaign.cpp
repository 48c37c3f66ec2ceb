// Robustness campaigns (design/campaign.hpp, docs/campaign.md): the spec's
// refusals, reproducibility (replay, threads, ranks, resume), a fragile design
// found failing by sampling and by the worst-case search, and the success
// rate's confidence interval against independent computations.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include <sys/wait.h>
#include <unistd.h>

#include "common/read_file.hpp"
#include "data_path.hpp"
#include "design/campaign.hpp"
#include "design/gain_set_reach_time.hpp"
#include "design/html_report.hpp"
#include "design/json_io.hpp"
#include "flight/sil_scenario.hpp"
#include "synthesis/des/formation_supervisors.hpp"
#include "gain_set_fixture.hpp"
#include "synthesis/state_space.hpp"

namespace hfc::campaign {
namespace {

using testing::data_path;

std::filesystem::path scratch(const std::string& prefix, const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid())) / name;
  std::filesystem::create_directories(d);
  return d;
}

std::string gain_set_file() { return std::string(HFC_TEST_GAINSET_DIR) + "/flight_test_2d.json"; }
const flight::GainSet& gains() {
  static const flight::GainSet g = flight::load_gain_set(gain_set_file()).get();
  return g;
}

// A campaign spec in a scratch folder: the line test shortened to 40 s (ring 1 comes at about 24 s).
std::string spec_file(const std::string& name, const std::string& body) {
  const auto dir = scratch("campaign", "specs");
  const std::string f = (dir / (name + ".json")).string();
  std::ofstream(f) << "{\"schema\": \"hfc.campaign/1\", \"name\": \"" << name << "\", \"scenarios\": [\"" << data_path("scenarios/section54_line.json")
                   << "\"], \"duration_s\": 40, " << body << "}";
  return f;
}

const char* kUncertain =
    "\"uncertainties\": {\"model_perturbation\": {\"kind\": \"multiplicative\", \"bound\": 0.1}, \"mass_pct\": 10, \"wind\": {\"speed_m_s\": [0, 3]},"
    " \"gps_sigma_scale\": [0.5, 1.5], \"ins_noise_scale\": [0.5, 2], \"initial_offset_m\": 5, \"command_delay_s\": [0, 0.02], \"link\": {\"loss_probability\": [0, 0.2], "
    "\"latency_s\": [0, 0.06]}}";

std::string read(const std::string& f) { return common::read_file(f).value_or("(missing " + f + ")"); }

TEST(CampaignSpec, RefusesWhatItCannotFlyNamingTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"\"samples\": 0", "/samples: expected a whole number from 1"},
      {"\"samples\": 2, \"bogus\": 1", "/bogus"},
      {"\"samples\": 2, \"uncertainties\": {\"wind\": {\"speed_m_s\": [3, 1]}}", "/uncertainties/wind/speed_m_s: expected low <= high"},
      {"\"samples\": 2, \"uncertainties\": {\"model_perturbation\": {\"kind\": \"sideways\", \"bound\": 0.1}}", "/model_perturbation/kind"},
      {"\"samples\": 2, \"uncertainties\": {\"model_perturbation\": {\"kind\": \"additive\", \"bound\": 2}}", "/model_perturbation/bound"},
      {"\"samples\": 2, \"uncertainties\": {\"link\": {\"loss_probability\": [0, 1]}}", "/link/loss_probability"},
      {"\"samples\": 2, \"criteria\": {\"confidence\": 1}", "/criteria/confidence"},
      {"\"samples\": 2, \"worst_case_search\": {}", "declares no uncertainty to search over"},
      // 50 % heavier than the HeLion's file: its rotor (1.6 x weight) still lifts it; the box corner is checked at load
      // all the same, and a thrust limit below hover is refused there (the mass factor 1.5 at u = 1 loads).
      {"\"samples\": 2, \"uncertainties\": {\"mass_pct\": 60}", "/uncertainties/mass_pct: expected more than 0 and at most 50"},
  };
  for (const auto& [body, expected] : cases) {
    try {
      load_campaign_spec(spec_file("refused", body));
      ADD_FAILURE() << "accepted: " << body;
    } catch (const DesignError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << body << "\n -> " << e.what();
    }
  }
}

TEST(CampaignSpec, BoxCoordinatesMapToTheDeclaredRanges) {
  const CampaignSpec c = load_campaign_spec(spec_file("box", std::string("\"samples\": 4, ") + kUncertain));
  EXPECT_EQ(box_coordinates(c.uncertainties),
            (std::vector<std::string>{"model_perturbation", "mass", "wind_speed", "wind_direction", "gps_sigma", "ins_noise", "offset_radius",
                                      "offset_angle", "command_delay", "link_loss", "link_latency"}));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int k = 0; k < 200; ++k) {
    std::vector<double> u(11);
    for (double& x : u) x = unit(rng);
    for (const auto& [name, v] : sample_parameters(c, u, c.scenarios[0])) {
      if (name == "model_perturbation_bound") { EXPECT_TRUE(v >= 0 && v <= 0.1) << v; }
      if (name == "mass_scale") { EXPECT_TRUE(v >= 0.9 && v <= 1.1) << v; }
      if (name == "wind_speed_m_s") { EXPECT_TRUE(v >= 0 && v <= 3) << v; }
      if (name == "command_delay_s") { EXPECT_NEAR(std::remainder(v, 0.005), 0, 1e-12) << "whole integration steps: " << v; }
      if (name == "link_latency_s") { EXPECT_NEAR(std::remainder(v, 0.02), 0, 1e-12) << "whole control ticks: " << v; }
      if (name == "link_loss_probability") { EXPECT_TRUE(v >= 0 && v <= 0.2) << v; }
    }
    // Every sampled scenario loads.
    const flight::ScenarioLoad l = flight::parse_scenario(sample_scenario(c, 0, u, 7, 9, {"follower"}, "t").dump(), c.scenario_files[0]);
    ASSERT_TRUE(l) << l.error;
    double ins = -1;
    for (const auto& [name, v] : sample_parameters(c, u, c.scenarios[0]))
      if (name == "ins_noise_scale") ins = v;
    EXPECT_TRUE(ins >= 0.5 && ins <= 2) << ins;
    EXPECT_DOUBLE_EQ(l->sil.velocity_noise_m_s, 0.05 * ins);
    EXPECT_DOUBLE_EQ(l->sil.angle_noise_rad, 0.002 * ins);
    EXPECT_LE(std::hypot(l->vehicles[1].initial_position.x() + 22.8, l->vehicles[1].initial_position.y() + 3.6), 5 + 1e-9);
  }
}

TEST(Campaign, SamplePointsDependOnlyOnTheSeedAndIndex) {
  const CampaignSpec c = load_campaign_spec(spec_file("points", std::string("\"samples\": 50, ") + kUncertain));
  for (long i = 0; i < 50; ++i) {
    const Point a = monte_carlo_point(c, i), b = monte_carlo_point(c, i);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.u, b.u);
    for (double x : a.u) EXPECT_TRUE(x >= 0 && x < 1);
    if (i > 0) { EXPECT_NE(a.seed, monte_carlo_point(c, i - 1).seed); }
  }
}

// The replay: the scenario written for a sample, loaded from its file and flown as hfc-fly would, gives the row's figures exactly.
TEST(Campaign, ASampleReplaysBitForBitFromItsScenarioFile) {
  const CampaignSpec c = load_campaign_spec(spec_file("replay", std::string("\"samples\": 8, ") + kUncertain));
  const auto dir = scratch("campaign", "replay");
  for (long i : {0L, 5L}) {
    const Point p = monte_carlo_point(c, i);
    const SampleResult row = fly_point(c, gains(), p);
    const std::string f = (dir / ("sample_" + std::to_string(i) + ".json")).string();
    std::ofstream(f) << point_scenario(c, gains(), p).dump(1);
    const flight::Scenario s = flight::load_scenario(f).get();
    const flight::RunSummary run = flight::run_scenario(s, gains(), (dir / "logs").string());
    const flight::VehicleRunSummary& fol = run.vehicles.at(1);
    double least = fol.min_true_separation_m;
    for (const flight::PairSeparation& ps : run.pairs) least = std::min(least, ps.min_true_separation_m);
    EXPECT_EQ(least, row.min_true_separation_m);
    EXPECT_FALSE(row.separation_lost);
    EXPECT_EQ(row.reached ? fol.time_to_ring1_s : -1.0, row.time_to_ring1_s);
    EXPECT_EQ(row.reached ? fol.worst_true_distance_after_ring1_m : -1.0, row.keeping_error_m);
    EXPECT_EQ(row.fault == "none", fol.fault == flight::FaultCause::None && run.vehicles[0].fault == flight::FaultCause::None);
  }
}

// Each flight's time to ring 1 against the abstraction's bound for where it started (analysis/reach_time.hpp):
// the row's ratio is the replayed flight's time over the bound of its start region, recomputed here from the
// replay's start cell; the aggregate counts the rows. Only the start uncertain (nominal wind, sensors and
// airframe), so every crossing is one the supervisor expects: what is left between flight and bound is the
// plant (velocity is not the command: the velocity loop lags it, most of all from the hover the formation
// starts from). Measured (2026-12-24, 40 samples): 1 over, at 108 % of a ring-2 start's 8.2 s.
TEST(Campaign, EachFlightIsSetAgainstTheAbstractionsBoundForItsStart) {
  const CampaignSpec c = load_campaign_spec(
      spec_file("bound", "\"samples\": 12, \"uncertainties\": {\"initial_offset_m\": 20}, \"worst\": {\"rank_by\": \"reach_bound_ratio\", \"keep\": 12}"));
  EXPECT_EQ(c.rank_by, Criterion::ReachBoundRatio);
  const flight::FormationGains& f = *gains().vehicle("follower")->formation;
  const auto dir = scratch("campaign", "bound");
  std::vector<SampleResult> rows;
  int judged = 0;
  for (long i = 0; i < 12; ++i) {
    const Point p = monte_carlo_point(c, i);
    rows.push_back(fly_point(c, gains(), p));
    const SampleResult& row = rows.back();
    const std::string file = (dir / ("sample_" + std::to_string(i) + ".json")).string();
    std::ofstream(file) << point_scenario(c, gains(), p).dump(1);
    const flight::RunSummary run = flight::run_scenario(flight::load_scenario(file).get(), gains(), (dir / "logs").string());
    const flight::VehicleRunSummary& fol = run.vehicles.at(1);
    ASSERT_GE(fol.formation_start_cell, 0) << "sample " << i;
    const formation::CellIndex start{fol.formation_start_cell / f.n_theta + 1, fol.formation_start_cell % f.n_theta + 1};
    if (start.ring == 1) {
      EXPECT_EQ(row.reach_bound_ratio, -1) << "sample " << i;  // nothing to bound
      continue;
    }
    const formation::ReachTimeBound b = reach_time_bound_of(f, fol.formation_start_offset_m);
    ASSERT_TRUE(b.certified());
    const double bound = b.by_start.at(des::region_name(start));
    // Not reached within the 40 s flown: judged only once the flight outlasted the bound.
    const double elapsed = fol.time_to_ring1_s >= 0 ? fol.time_to_ring1_s : row.duration_s - fol.formation_start_s;
    if (fol.time_to_ring1_s < 0 && elapsed <= bound) {
      EXPECT_EQ(row.reach_bound_ratio, -1) << "sample " << i;
      continue;
    }
    EXPECT_DOUBLE_EQ(row.reach_bound_s, bound) << "sample " << i;
    EXPECT_DOUBLE_EQ(row.reach_bound_ratio, elapsed / bound) << "sample " << i;
    ++judged;
  }
  EXPECT_GE(judged, 8);
  const Aggregate a = aggregate(c, rows);
  EXPECT_EQ(a.reach_bound_judged, judged);
  long over = 0;
  for (const SampleResult& r : rows) over += r.reach_bound_ratio > 1;
  EXPECT_EQ(a.reach_bound_over, over);
  EXPECT_GE(a.worst_reach_bound_ratio, 0);
  // As a criterion (rank_by, the search): the ratio negated, larger worse; not judged counts as 0. Among the
  // samples that succeeded, the worst ranked is the one with the largest ratio.
  long worst_success = -1;
  double largest = -1;
  for (const SampleResult& r : rows) {
    EXPECT_EQ(r.objective(Criterion::ReachBoundRatio), r.reach_bound_ratio < 0 ? 0.0 : -r.reach_bound_ratio);
    if (r.success && r.reach_bound_ratio > largest) largest = r.reach_bound_ratio, worst_success = r.point.index;
  }
  ASSERT_GE(worst_success, 0);
  for (long i : a.worst)
    if (rows.at(static_cast<std::size_t>(i)).success) {
      EXPECT_EQ(i, worst_success);
      break;
    }
  std::printf("against the bound of each start: %ld of %ld over, largest %.0f %%\n", a.reach_bound_over, a.reach_bound_judged,
              100 * a.worst_reach_bound_ratio);
  // The row round-trips through the journal; a row without the figures (a /3 journal's) is refused.
  EXPECT_EQ(SampleResult::from_json(rows.front().to_json()).reach_bound_ratio, rows.front().reach_bound_ratio);
  nlohmann::json old = rows.front().to_json();
  old.erase("reach_bound_ratio");
  EXPECT_THROW(SampleResult::from_json(old), DesignError);
}

TEST(Campaign, TheAggregateIsTheSameOnOneOrTwoThreadsAndAfterAnInterruption) {
  const std::string spec = spec_file("threads", std::string("\"samples\": 10, ") + kUncertain);
  const CampaignSpec c = load_campaign_spec(spec);
  auto run = [&](const std::string& name, int threads, long max_new = -1) {
    CampaignOptions o;
    o.threads = threads;
    o.out_dir = scratch("campaign", name).string();
    o.max_new_samples = max_new;
    return run_campaign(c, gains(), o);
  };
  const CampaignResult one = run("one_thread", 1), two = run("two_threads", 2);
  ASSERT_TRUE(one.complete);
  ASSERT_TRUE(two.complete);
  EXPECT_EQ(one.digest, two.digest);
  ASSERT_EQ(one.rows.size(), 10u);
  for (std::size_t i = 0; i < one.rows.size(); ++i) EXPECT_EQ(one.rows[i].to_json().dump(), two.rows[i].to_json().dump()) << i;
  // What the design certified holds in flight, whatever the sample: the commanded field within the vertex table's
  // velocity bound (1e-9 m/s: the interpolation's rounding).
  const double v_max = gains().vehicle("follower")->formation->v_max_m_s;
  for (const SampleResult& r : one.rows) {
    ASSERT_FALSE(std::isnan(r.velocity_margin_m_s)) << r.point.index;
    EXPECT_GE(r.velocity_margin_m_s, -1e-9) << "sample " << r.point.index << " commanded beyond v_max";
    EXPECT_LE(r.velocity_margin_m_s, v_max);
  }

  // Interrupted after 4 samples, then resumed: the same rows and digest, the 4 not flown again.
  const CampaignResult part = run("resumed", 2, 4);
  EXPECT_FALSE(part.complete);
  EXPECT_EQ(part.rows.size(), 4u);
  const CampaignResult rest = run("resumed", 2);
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.resumed, 4);
  EXPECT_EQ(rest.flown, 6);
  EXPECT_EQ(rest.digest, one.digest);

  // Killed while writing a row: the torn line is cut off and that sample flown again.
  const std::string journal = scratch("campaign", "resumed").string() + "/samples.jsonl";
  std::string bytes = read(journal);
  bytes.resize(bytes.size() - 40);
  std::ofstream(journal, std::ios::binary | std::ios::trunc) << bytes;
  const CampaignResult torn = run("resumed", 1);
  EXPECT_EQ(torn.resumed, 9);
  EXPECT_EQ(torn.flown, 1);
  EXPECT_EQ(torn.digest, one.digest);

  // The aggregate's files are equal too.
  for (const auto* r : {&one, &torn}) {
    const auto d = scratch("campaign", r == &one ? "out_one" : "out_torn").string();
    write_results(c, gains(), *r, aggregate(c, r->rows), std::nullopt, d);
  }
  EXPECT_EQ(read(scratch("campaign", "out_one").string() + "/campaign.json"), read(scratch("campaign", "out_torn").string() + "/campaign.json"));
  EXPECT_EQ(read(scratch("campaign", "out_one").string() + "/samples.csv"), read(scratch("campaign", "out_torn").string() + "/samples.csv"));
}

// Followers among themselves count: on the ring of eight two neighbours (40 m
// apart) are closer than any follower to the leader (52.3 m), so the row's
// separation is a follower pair's, not the leader-follower minimum it once was.
TEST(Campaign, TheSeparationCoversFollowerPairs) {
  const flight::GainSet ring = flight::load_gain_set(std::string(HFC_TEST_GAINSET_DIR) + "/ring_8.json").get();
  const auto dir = scratch("campaign", "ring");
  const std::string f = (dir / "ring.json").string();
  std::ofstream(f) << "{\"schema\": \"hfc.campaign/1\", \"name\": \"ring\", \"scenarios\": [\"" << data_path("scenarios/ring_8_line.json")
                   << "\"], \"duration_s\": 8, \"samples\": 1}";
  const CampaignSpec c = load_campaign_spec(f);
  const SampleResult row = fly_point(c, ring, monte_carlo_point(c, 0));
  ASSERT_FALSE(row.separation_lost);
  const std::string sample = (dir / "sample.json").string();
  std::ofstream(sample) << point_scenario(c, ring, monte_carlo_point(c, 0)).dump(1);
  const flight::Scenario s = flight::load_scenario(sample).get();
  const flight::RunSummary run = flight::run_scenario(s, ring, (dir / "logs").string());
  double least_pair = std::numeric_limits<double>::infinity(), least_leader = std::numeric_limits<double>::infinity();
  for (const flight::PairSeparation& ps : run.pairs)
    if (ps.a != "leader" && ps.b != "leader") least_pair = std::min(least_pair, ps.min_true_separation_m);
  for (const flight::VehicleRunSummary& v : run.vehicles)
    if (v.min_true_separation_m >= 0) least_leader = std::min(least_leader, v.min_true_separation_m);
  ASSERT_LT(least_pair, least_leader) << "the case does not tell a follower pair from the leader";
  EXPECT_EQ(row.min_true_separation_m, least_pair);
}

// A shipped leader-follower scenario written into `dir` as `file` with absolute
// paths, the follower flying `follower_mission` (a shipped mission's name).
std::string scenario_copy(const std::filesystem::path& dir, const std::string& name, const std::string& follower_mission, const std::string& file) {
  io::json sc = io::read_json_file(data_path("scenarios/" + name + ".json"));
  sc["model"] = data_path("helion/model.json");
  sc["vehicles"][0]["mission"] = data_path("missions/leader_line.json");
  sc["vehicles"][1]["mission"] = data_path("missions/" + follower_mission + ".json");
  const std::string scenario = (dir / file).string();
  std::ofstream(scenario) << sc.dump(1);
  return scenario;
}

// A sample that flies into a declared obstacle fails, whatever else it did:
// the Section 5.4 line with the mast on the follower's slot path and the plain
// formation mission (the follower goes 2.5 m into it; tests/flight, Obstacle).
TEST(Campaign, ASampleThatViolatesAnObstacleFails) {
  const auto dir = scratch("campaign", "obstacle");
  const std::string scenario = scenario_copy(dir, "section54_line_obstacle", "follower_formation", "plain.json");
  const std::string f = (dir / "spec.json").string();
  std::ofstream(f) << "{\"schema\": \"hfc.campaign/1\", \"name\": \"obstacle\", \"scenarios\": [\"" << scenario << "\"], \"duration_s\": 80, \"samples\": 1}";
  const CampaignSpec c = load_campaign_spec(f);
  const SampleResult row = fly_point(c, gains(), monte_carlo_point(c, 0));
  EXPECT_TRUE(row.reached && row.kept && row.fault == "none") << "the formation itself is flown as usual";
  EXPECT_GT(row.obstacle_violations, 0);
  EXPECT_FALSE(row.success);
  EXPECT_EQ(SampleResult::from_json(row.to_json()).obstacle_violations, row.obstacle_violations);
  // The row's clearance is the flight's least, negative inside the mast (the follower went 2.5 m into it).
  EXPECT_LT(row.min_obstacle_clearance_m, 0);
  EXPECT_FALSE(row.obstacle_clearance_lost);
  EXPECT_EQ(SampleResult::from_json(row.to_json()).min_obstacle_clearance_m, row.min_obstacle_clearance_m);
  EXPECT_EQ(row.objective(Criterion::MinObstacleClearance), row.min_obstacle_clearance_m);
  const Aggregate a = aggregate(c, {row});
  EXPECT_EQ(a.worst_obstacle_clearance_m, row.min_obstacle_clearance_m);
  EXPECT_EQ(a.worst_obstacle_clearance_index, 0);
}

// Without a declared obstacle there is no clearance (null in the row, infinite in
// the aggregate, never the worst); a lost one is worse than any number.
TEST(Campaign, AnObstacleClearanceIsAbsentWithoutObstaclesAndLostIsTheWorst) {
  CampaignSpec c = load_campaign_spec(spec_file("clearances", "\"samples\": 3"));
  std::vector<SampleResult> rows(3);
  for (long i = 0; i < 3; ++i) rows[i].point.index = i, rows[i].success = true;
  EXPECT_TRUE(SampleResult::from_json(rows[0].to_json()).to_json().at("min_obstacle_clearance_m").is_null());
  EXPECT_TRUE(std::isinf(SampleResult::from_json(rows[0].to_json()).min_obstacle_clearance_m));
  EXPECT_TRUE(std::isinf(aggregate(c, rows).worst_obstacle_clearance_m));
  rows[0].min_obstacle_clearance_m = 7.5, rows[2].min_obstacle_clearance_m = -0.5;  // negative: inside the obstacle
  Aggregate a = aggregate(c, rows);
  EXPECT_EQ(a.worst_obstacle_clearance_m, -0.5);
  EXPECT_EQ(a.worst_obstacle_clearance_index, 2);
  c.rank_by = Criterion::MinObstacleClearance;
  EXPECT_EQ(aggregate(c, rows).worst, (std::vector<long>{2, 0, 1}));
  rows[1].obstacle_clearance_lost = true, rows[1].success = false;
  a = aggregate(c, rows);
  EXPECT_TRUE(std::isnan(a.worst_obstacle_clearance_m));
  EXPECT_EQ(a.worst_obstacle_clearance_index, 1);
  EXPECT_LT(rows[1].objective(Criterion::MinObstacleClearance), rows[2].objective(Criterion::MinObstacleClearance));
  EXPECT_TRUE(SampleResult::from_json(rows[1].to_json()).obstacle_clearance_lost);
}

// The leader's hold drag (what an obstacle certificate tolerates up to a bound)
// is kept per row and its largest, with its sample, in the aggregate; none
// dragged reads index -1.
TEST(Campaign, TheLeadersHoldDragIsKeptPerRowAndItsLargestInTheAggregate) {
  const CampaignSpec c = load_campaign_spec(spec_file("drags", "\"samples\": 3"));
  std::vector<SampleResult> rows(3);
  for (long i = 0; i < 3; ++i) rows[i].point.index = i, rows[i].success = true;
  EXPECT_EQ(aggregate(c, rows).worst_leader_hold_drag_index, -1);
  rows[0].leader_hold_drag_m = 1.5, rows[2].leader_hold_drag_m = 4.25;
  const Aggregate a = aggregate(c, rows);
  EXPECT_EQ(a.worst_leader_hold_drag_m, 4.25);
  EXPECT_EQ(a.worst_leader_hold_drag_index, 2);
  EXPECT_EQ(SampleResult::from_json(rows[2].to_json()).leader_hold_drag_m, 4.25);
  io::json without = rows[0].to_json();
  without.erase("leader_hold_drag_m");
  EXPECT_THROW(SampleResult::from_json(without), DesignError) << "a row from before the field is refused, not read as never dragged";
}

// A follower moved to a new slot it has not reached is not "reached", whatever
// it did before: "kept" is counted only once ring 1 is reached, so a sample
// whose follower flew away from its new slot (seen: a 5 m/s wind in the wedge's
// reconfiguration, 57 m from the slot at the end) had passed as a success.
// Here the run ends 1.5 s after the slot moves 10 m.
TEST(Campaign, AFollowerThatHasNotReachedItsNewSlotIsNotReached) {
  const auto dir = scratch("campaign", "reconfigure");
  const std::string scenario = scenario_copy(dir, "section54_line_reconfigure", "follower_reconfigure", "reconfigure.json");
  auto flown = [&](double duration) {
    const std::string f = (dir / "spec.json").string();
    std::ofstream(f) << "{\"schema\": \"hfc.campaign/1\", \"name\": \"reconfigure\", \"scenarios\": [\"" << scenario
                     << "\"], \"duration_s\": " << duration << ", \"samples\": 1}";
    const CampaignSpec c = load_campaign_spec(f);
    return fly_point(c, gains(), monte_carlo_point(c, 0));
  };
  const SampleResult before = flown(59);  // the slot moves at 61 s (60 s into the mission)
  EXPECT_TRUE(before.reached && before.kept && before.success);
  const SampleResult moved = flown(62.5);
  EXPECT_FALSE(moved.reached);
  EXPECT_FALSE(moved.success);
  EXPECT_EQ(moved.fault, "none");
}

// The certified reconfiguration (data/campaigns/wedge_4_line_abreast.json) under
// every uncertainty of its campaign but the wind: every sample reaches every
// step's ring 1 before the next, keeps it, and no two of the five vehicles come
// within the 3 m separation. (With the wind, which the velocity modes do not
// hold against, it is not cleared: docs/campaign.md.)
TEST(Campaign, TheCertifiedReconfigurationHoldsUnderEveryUncertaintyButTheWind) {
  const auto dir = scratch("campaign", "reconfiguration");
  io::json spec = io::read_json_file(data_path("campaigns/wedge_4_line_abreast.json"));
  spec["scenarios"] = {data_path("scenarios/wedge_4_line_abreast.json")};
  spec["uncertainties"].erase("wind");
  spec["samples"] = 12;
  const std::string f = (dir / "no_wind.json").string();
  std::ofstream(f) << spec.dump(1);
  const CampaignSpec c = load_campaign_spec(f);
  static const flight::GainSet wedge = flight::load_gain_set(std::string(HFC_TEST_GAINSET_DIR) + "/wedge_4.json").get();
  CampaignOptions o;
  o.out_dir = (dir / "out").string();
  const CampaignResult r = run_campaign(c, wedge, o);
  ASSERT_TRUE(r.complete);
  ASSERT_EQ(r.rows.size(), 12u);
  for (const SampleResult& row : r.rows) {
    EXPECT_TRUE(row.success) << "sample " << row.point.index << ": reached " << row.reached << ", kept " << row.kept << ", fault " << row.fault;
    EXPECT_GE(row.min_true_separation_m, 3) << "sample " << row.point.index;
  }
}

// Position hold (data/gainsets/wedge_4_hold.json) against the velocity modes'
// drift: on the first 20 samples of the reconfiguration's campaign, wind
// included, the same gains without hold succeed in 8 and fault on altitude
// in 6; with it 17 succeed and none faults on altitude (measured; docs/campaign.md
// "Position hold"). Asserted with room for the platform's last bits: at least
// five more successes and fewer altitude faults.
TEST(Campaign, PositionHoldKeepsMoreOfTheReconfigurationInTheWind) {
  const auto dir = scratch("campaign", "hold");
  io::json spec = io::read_json_file(data_path("campaigns/wedge_4_line_abreast.json"));
  spec["scenarios"] = {data_path("scenarios/wedge_4_line_abreast.json")};
  spec["samples"] = 20;
  const std::string f = (dir / "spec.json").string();
  std::ofstream(f) << spec.dump(1);
  const CampaignSpec c = load_campaign_spec(f);
  auto flown = [&](const char* set) {
    const flight::GainSet g = flight::load_gain_set(std::string(HFC_TEST_GAINSET_DIR) + "/" + set + ".json").get();
    CampaignOptions o;
    o.out_dir = (dir / set).string();
    const CampaignResult r = run_campaign(c, g, o);
    EXPECT_TRUE(r.complete);
    int successes = 0, altitude = 0;
    for (const SampleResult& row : r.rows) {
      successes += row.success;
      altitude += row.fault.rfind("altitude", 0) == 0;
    }
    return std::pair{successes, altitude};
  };
  const auto [plain, plain_altitude] = flown("wedge_4");
  const auto [held, held_altitude] = flown("wedge_4_hold");
  EXPECT_GE(held, plain + 5) << "without hold " << plain << " of 20, with it " << held;
  EXPECT_LT(held_altitude, plain_altitude);
}

// The Section 5.4 line campaign (200 samples, every uncertainty) clears its
// criteria with position and heading hold (data/gainsets/flight_test_2d_hold.json):
// 197 of 200 measured (196 with position hold alone), lower 95 % bound 0.957
// against the required 0.9, worst separation 8.4 m against 3 m. Without the hold
// the same campaign is 111 of 200, not cleared (docs/campaign.md).
// Flies a shipped campaign (data/campaigns/NAME.json) with a test gain set and
// expects its criteria met: the lower confidence bound at 0.9, every pair 3 m.
CampaignResult expect_cleared(const std::string& name, const flight::GainSet& g) {
  const CampaignSpec c = load_campaign_spec(data_path("campaigns/" + name + ".json"));
  CampaignOptions o;
  o.out_dir = scratch("campaign", name).string();
  CampaignResult r = run_campaign(c, g, o);
  EXPECT_TRUE(r.complete);
  const Aggregate a = aggregate(c, r.rows);
  EXPECT_EQ(criteria_verdict(c, a), "");
  EXPECT_GE(a.success.lo, 0.9) << a.success.rate;
  EXPECT_GE(a.worst_separation_m, 3);
  // The switch-blend certificate under every sample's uncertainty (docs/formation.md "Switch blends"): the
  // 2-D sets' in-model switches never cut (Delta t = tau_d), so each cut follows an off-model detection,
  // at most its four vertices; the aggregate adds up the rows.
  long cuts = 0;
  for (const SampleResult& row : r.rows) {
    EXPECT_LE(row.blend_cuts, 4 * row.off_model_detections) << "sample " << row.point.index;
    cuts += row.blend_cuts;
  }
  EXPECT_EQ(a.blend_cuts, cuts);
  EXPECT_GT(a.detections, 0);
  return r;
}

TEST(Campaign, TheSection54LineCampaignClearsWithPositionHold) {
  expect_cleared("section54_line", flight::load_gain_set(std::string(HFC_TEST_GAINSET_DIR) + "/flight_test_2d_hold.json").get());
}

// The reconfiguration flown on ring 1 (data/campaigns/wedge_4_line_abreast_on_ring1.json,
// 100 samples, wind up to 5 m/s included) clears its criteria: 97 of 100
// measured, lower 95 % bound 0.915 against 0.9. The same formed starts with
// the on-time missions of wedge_4_line_abreast: 85 of 100, not cleared
// (docs/campaign.md "Stepping on ring 1"); here their first 40 samples: 39 on
// ring 1 against 34 on time, asserted with room: at least three more.
TEST(Campaign, TheReconfigurationOnRing1ClearsItsCampaign) {
  const flight::GainSet g = flight::load_gain_set(std::string(HFC_TEST_GAINSET_DIR) + "/wedge_4_hold.json").get();
  const CampaignResult r = expect_cleared("wedge_4_line_abreast_on_ring1", g);
  ASSERT_GE(r.rows.size(), 40u);
  // On time from the same starts: the ring-1 scenario with the on-time missions.
  const auto dir = scratch("campaign", "on_time_formed");
  io::json sc = io::read_json_file(data_path("scenarios/wedge_4_line_abreast_on_ring1.json"));
  sc["model"] = data_path("helion/model.json");
  sc["vehicles"][0]["mission"] = data_path("missions/leader_line.json");
  for (int k = 1; k <= 4; ++k) sc["vehicles"][k]["mission"] = data_path("missions/wedge_4_line_abreast/f" + std::to_string(k) + ".json");
  const std::string scenario = (dir / "scenario.json").string();
  std::ofstream(scenario) << sc.dump(1);
  io::json spec = io::read_json_file(data_path("campaigns/wedge_4_line_abreast_on_ring1.json"));
  spec["scenarios"] = {scenario};
  spec["samples"] = 40;
  const std::string f = (dir / "spec.json").string();
  std::ofstream(f) << spec.dump(1);
  const CampaignSpec on_time = load_campaign_spec(f);
  CampaignOptions o;
  o.out_dir = (dir / "out").string();
  const CampaignResult t = run_campaign(on_time, g, o);
  ASSERT_TRUE(t.complete);
  int ring1 = 0, timed = 0;
  for (long i = 0; i < 40; ++i) ring1 += r.rows[static_cast<std::size_t>(i)].success, timed += t.rows[static_cast<std::size_t>(i)].success;
  EXPECT_GE(ring1, timed + 3) << "on ring 1 " << ring1 << " of 40, on time " << timed;
}

// A sample whose separation was lost (NaN) is the worst there is: it fails, it
// is the aggregate's worst whatever the other samples' distances, and a stated
// minimum separation is not met. (Skipping it, as the aggregate once did, reported
// the others' 5 m and cleared the campaign.)
TEST(Campaign, ALostSeparationIsTheWorstAndIsNotCleared) {
  CampaignSpec c = load_campaign_spec(spec_file("lost", "\"samples\": 3"));
  c.min_separation_m = 3.0;
  std::vector<SampleResult> rows(3);
  for (long i = 0; i < 3; ++i) {
    rows[i].point.index = i;
    rows[i].reached = rows[i].kept = rows[i].success = true;
    rows[i].min_true_separation_m = 5 + i;
  }
  EXPECT_TRUE(criteria_verdict(c, aggregate(c, rows)).empty());
  rows[1].separation_lost = true;
  rows[1].success = false;
  const Aggregate a = aggregate(c, rows);
  EXPECT_TRUE(std::isnan(a.worst_separation_m));
  EXPECT_EQ(a.worst_separation_index, 1);
  const std::string why = criteria_verdict(c, a);
  EXPECT_NE(why.find("lost"), std::string::npos) << why;
  EXPECT_LT(rows[1].objective(Criterion::MinSeparation), rows[0].objective(Criterion::MinSeparation));
  EXPECT_EQ(a.worst.front(), 1);
  // Through a row's JSON (the journal) and back.
  EXPECT_TRUE(SampleResult::from_json(rows[1].to_json()).separation_lost);
  EXPECT_FALSE(SampleResult::from_json(rows[0].to_json()).separation_lost);
}

TEST(Campaign, AJournalOfAnotherCampaignIsRefused) {
  const CampaignSpec a = load_campaign_spec(spec_file("journal_a", "\"samples\": 2, \"seed\": 1"));
  const CampaignSpec b = load_campaign_spec(spec_file("journal_b", "\"samples\": 2, \"seed\": 2"));
  CampaignOptions o;
  o.out_dir = scratch("campaign", "journal").string();
  o.max_new_samples = 1;
  run_campaign(a, gains(), o);
  try {
    run_campaign(b, gains(), o);
    ADD_FAILURE() << "resumed another campaign's journal";
  } catch (const DesignError& e) {
    EXPECT_NE(std::string(e.what()).find("another campaign"), std::string::npos) << e.what();
  }  // A journal of an earlier row schema (/3: without the time-to-ring-1 bound's figures) is not resumed.
  CampaignOptions old;
  old.out_dir = scratch("campaign", "journal_v3").string();
  std::ofstream(old.out_dir + "/samples.jsonl") << "{\"schema\": \"hfc.campaign_journal/3\", \"spec_digest\": \"x\"}\n";
  try {
    run_campaign(a, gains(), old);
    ADD_FAILURE() << "resumed a /3 journal";
  } catch (const DesignError& e) {
    EXPECT_NE(std::string(e.what()).find("a journal of schema hfc.campaign_journal/3"), std::string::npos) << e.what();
  }
}

// A deliberately fragile case: additive model perturbations up to half of each
// row's largest derivative (the design's margins were never meant to cover that).
// Both sampling and the search must find it failing; the control case, 2 %
// multiplicative, must not fail in sampling on the same seeds.
TEST(Campaign, AFragileDesignIsFoundFailingBySamplingAndBySearch) {
  const std::string search = ", \"worst_case_search\": {\"criterion\": \"min_separation_m\", \"global_evaluations\": 10, \"local_evaluations\": 4}";
  const CampaignSpec fragile = load_campaign_spec(
      spec_file("fragile", "\"samples\": 10, \"seed\": 3, \"uncertainties\": {\"model_perturbation\": {\"kind\": \"additive\", \"bound\": 0.5}}" + search));
  const CampaignSpec sound = load_campaign_spec(
      spec_file("sound", "\"samples\": 10, \"seed\": 3, \"uncertainties\": {\"model_perturbation\": {\"kind\": \"multiplicative\", \"bound\": 0.02}}" + search));
  CampaignOptions o;
  o.out_dir = scratch("campaign", "fragile").string();
  const CampaignResult f = run_campaign(fragile, gains(), o);
  const Aggregate fa = aggregate(fragile, f.rows);
  EXPECT_GT(fa.samples - fa.success.successes, 0) << "sampling found no failure";
  const SearchResult fs = worst_case_search(fragile, gains(), f.rows);
  EXPECT_FALSE(fs.worst.success) << "the search found no failure in " << fs.evaluations << " evaluations";
  EXPECT_EQ(fs.evaluations, 14) << "the budget: 10 global + 4 local";

  o.out_dir = scratch("campaign", "sound").string();
  const CampaignResult s = run_campaign(sound, gains(), o);
  const Aggregate sa = aggregate(sound, s.rows);
  EXPECT_EQ(sa.success.successes, sa.samples) << "the control case failed: the test would not tell fragile from sound";
}

// Clopper-Pearson against closed forms (k = 0 and k = n), against its definition
// evaluated by direct binomial sums (an independent computation), and its
// coverage on Bernoulli trials of known probability.
double binomial_tail_at_least(long k, long n, double p) {
  double s = 0;
  for (long i = k; i <= n; ++i) s += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) + i * std::log(p) + (n - i) * std::log1p(-p));
  return s;
}

TEST(ClopperPearson, MatchesClosedFormsAndItsDefinition) {
  for (long n : {1L, 5L, 20L, 100L, 1000L}) {
    const Proportion none = clopper_pearson(0, n, 0.95), all = clopper_pearson(n, n, 0.95);
    EXPECT_NEAR(none.hi, 1 - std::pow(0.025, 1.0 / n), 1e-12) << n;
    EXPECT_EQ(none.lo, 0);
    EXPECT_NEAR(all.lo, std::pow(0.025, 1.0 / n), 1e-12) << n;
    EXPECT_EQ(all.hi, 1);
  }
  // P(X >= k | lo) = alpha/2 and P(X <= k | hi) = alpha/2, summed directly (1e-9: the sums' rounding, far below any use).
  for (long n : {10L, 37L, 60L})
    for (long k = 1; k < n; k += 3)
      for (double conf : {0.9, 0.95, 0.99}) {
        const Proportion p = clopper_pearson(k, n, conf);
        EXPECT_NEAR(binomial_tail_at_least(k, n, p.lo), (1 - conf) / 2, 1e-9) << k << "/" << n;
        EXPECT_NEAR(1 - binomial_tail_at_least(k + 1, n, p.hi), (1 - conf) / 2, 1e-9) << k << "/" << n;
        EXPECT_LT(p.lo, p.rate);
        EXPECT_GT(p.hi, p.rate);
      }
}

TEST(ClopperPearson, CoversAKnownProbabilityAtLeastAsOftenAsItsConfidence) {
  std::mt19937_64 rng(11);
  for (double truth : {0.5, 0.8, 0.97}) {
    std::bernoulli_distribution trial(truth);
    int covered = 0;
    const int reps = 4000;
    for (int r = 0; r < reps; ++r) {
      long k = 0;
      for (int i = 0; i < 40; ++i) k += trial(rng);
      const Proportion p = clopper_pearson(k, 40, 0.95);
      covered += p.lo <= truth && truth <= p.hi;
    }
    // The exact interval covers at least 95 % for every p; 4000 repetitions estimate that to +-0.34 % (1 sigma), so 94 % is 3 sigma below.
    EXPECT_GE(covered, 0.94 * reps) << "p = " << truth;
  }
}

// The export gate: the set is written only if the campaign clears it, and the
// written set carries the campaign's figures, its digest and the digest of the
// set the campaign flew (the same set without the gate's checks).
TEST(CampaignGate, TheExportWritesOnlyWhatTheCampaignClearsAndRecordsIt) {
  const std::string campaign_spec = spec_file("gate", std::string("\"samples\": 4, ") + kUncertain);
  GainSetSpec spec = testing::flight_test_gain_set_spec();
  const GainSetCandidate& c = testing::flight_test_candidate();
  const auto dir = scratch("campaign", "gate");
  const ExportResult plain = export_gain_set(spec, c, (dir / "plain.json").string(), testing::fixed_time());
  ASSERT_TRUE(plain.written);

  spec.campaign = GainSetSpec::CampaignGate{campaign_spec, 0.0, 1.0};
  ExportOptions o = testing::fixed_time();
  o.campaign_dir = (dir / "cleared.campaign").string();
  const ExportResult cleared = export_gain_set(spec, c, (dir / "cleared.json").string(), o);
  ASSERT_TRUE(cleared.written);
  const flight::GainSet g = flight::load_gain_set((dir / "cleared.json").string()).get();
  int gate_checks = 0;
  for (const flight::ValidationItem& v : g.validation)
    if (v.check.rfind("campaign: ", 0) == 0) {
      ++gate_checks;
      EXPECT_TRUE(v.passed) << v.check;
      EXPECT_NE(v.figure.find("flown on the set without this check, digest " + plain.digest), std::string::npos) << v.figure;
      EXPECT_NE(v.figure.find(io::read_json_file(o.campaign_dir + "/campaign.json")["digest"].get<std::string>()), std::string::npos) << v.figure;
    }
  EXPECT_EQ(gate_checks, 2);
  EXPECT_NE(g.digest, plain.digest) << "the gate's checks are part of the content";
  EXPECT_EQ(flight::judge_gain_set(g, *c.airframe), "");

  // The gain-set report takes the campaign that cleared the set (it cites it), and that campaign for the
  // set it flew; not for another set.
  const ReportFiles rep = write_gain_set_file_report((dir / "cleared.json").string(), (dir / "report").string(), o.campaign_dir);
  const std::string page = read(rep.html);
  EXPECT_NE(page.find("<h2>Campaign gate</h2>"), std::string::npos);
  EXPECT_NE(page.find("this set without its gate's checks"), std::string::npos);
  EXPECT_NE(page.find("campaign: separation_cdf"), std::string::npos);
  EXPECT_NO_THROW(write_gain_set_file_report((dir / "plain.json").string(), (dir / "report_plain").string(), o.campaign_dir));
  EXPECT_THROW(write_gain_set_file_report(std::string(HFC_TEST_GAINSET_DIR) + "/simulation_2d.json", (dir / "report_other").string(), o.campaign_dir), DesignError);
  EXPECT_FALSE(std::filesystem::exists(dir / "report_other" / "report.html"));

  // Four samples cannot show 99 % at 95 % confidence: refused, nothing written, the failed check named.
  spec.campaign = GainSetSpec::CampaignGate{campaign_spec, 0.99, std::nullopt};
  o.campaign_dir = (dir / "refused.campaign").string();
  const ExportResult refused = export_gain_set(spec, c, (dir / "refused.json").string(), o);
  EXPECT_FALSE(refused.written);
  EXPECT_FALSE(std::filesystem::exists(dir / "refused.json"));
  ASSERT_FALSE(refused.checks.empty());
  EXPECT_FALSE(refused.checks.back().passed);
  EXPECT_NE(refused.checks.back().check.find("campaign: success rate"), std::string::npos) << refused.checks.back().check;
}

TEST(CampaignGate, AGainSetSpecGateIsCheckedAtLoad) {
  const std::string base = *common::read_file(data_path("gainsets/flight_test_2d.json"));
  const auto dir = scratch("campaign", "gate_specs");
  auto with = [&](const std::string& gate) {
    std::string t = base;
    t.replace(t.find("\"schema\""), 0, "\"campaign\": " + gate + ", ");
    // the spec's relative paths, made absolute
    for (auto at = t.find("\"../"); at != std::string::npos; at = t.find("\"../", at + 1)) t.replace(at, 4, "\"" + data_path(""));
    const std::string f = (dir / "spec.json").string();
    std::ofstream(f) << t;
    return f;
  };
  for (const auto& [gate, expected] : {std::pair{std::string("{\"spec\": \"") + spec_file("g", "\"samples\": 2") + "\"}", "requires min_success_rate"},
                                       std::pair{std::string("{\"spec\": \"/no/such.json\", \"min_separation_m\": 2}"), "/no/such.json"},
                                       std::pair{std::string("{\"spec\": \"x\", \"min_success_rate\": 2}"), "/campaign/min_success_rate"}}) {
    try {
      load_gain_set_spec(with(gate));
      ADD_FAILURE() << gate;
    } catch (const DesignError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

// As users run it: hfc-campaign, its exit status on criteria not met, the
// scenario command and hfc-fly's replay, and the same aggregate under mpirun -np 2.
std::string shell(const std::string& cmd, int& rc) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  rc = WEXITSTATUS(pclose(p));
  return out;
}

TEST(CampaignCommand, HelpVersionAndMalformedLines) {
  int rc = -1;
  for (const std::string sub : {"", "scenario "}) {
    const std::string help = shell(std::string(HFC_CAMPAIGN_EXE) + " " + sub + "--help 2>/dev/null #", rc);  // stdout alone
    EXPECT_EQ(rc, 0) << help;
    EXPECT_NE(help.find("Usage: hfc-campaign"), std::string::npos) << help;
  }
  EXPECT_NE(shell(std::string(HFC_CAMPAIGN_EXE) + " --version", rc).find("hfc.campaign/1"), std::string::npos);
  EXPECT_EQ(rc, 0);
  for (const std::string bad : {"", "spec.json --gains g", "spec.json --gains g --out o --threads -1", "spec.json --gains g --out o --bogus",
                                "scenario spec.json --gains g --out o", "scenario spec.json --gains g --out o --sample x"}) {
    const std::string out = shell(std::string(HFC_CAMPAIGN_EXE) + " " + bad, rc);
    EXPECT_EQ(rc, 2) << bad << ": " << out;
    EXPECT_NE(out.find("usage: hfc-campaign"), std::string::npos) << bad << ": " << out;
  }
}

TEST(CampaignCommand, ClearanceVerdictReplayAndMpiRanks) {
  const std::string spec = spec_file("command", std::string("\"samples\": 6, ") + kUncertain +
                                                    ", \"criteria\": {\"min_success_rate\": 0.99}, \"worst\": {\"keep\": 2}");
  const std::string one = scratch("campaign", "cmd_one").string(), ranks = scratch("campaign", "cmd_ranks").string();
  int rc = 0;
  const std::string out = shell(std::string(HFC_CAMPAIGN_EXE) + " " + spec + " --gains " + gain_set_file() + " --out " + one + " --threads 1", rc);
  // 6 samples cannot show a 99 % rate at 95 % confidence (the bound is at most 0.61 with 6 of 6): not cleared, exit 1.
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("NOT CLEARED"), std::string::npos) << out;
  for (const char* f : {"campaign.json", "samples.csv", "samples.json", "samples.jsonl", "report.html"}) EXPECT_TRUE(std::filesystem::exists(one + "/" + f)) << f;
  // The report: every figure embedded (as SVG), the start map's markers where the samples started.
  const std::string page = read(one + "/report.html");
  std::size_t images = 0;
  for (auto at = page.find("data:image/svg+xml;base64,"); at != std::string::npos; at = page.find("data:image/svg+xml;base64,", at + 1)) ++images;
  EXPECT_EQ(images, 5u) << "histogram, separation CDF, time over the bound's CDF, start map, worst tracks";
  EXPECT_TRUE(std::filesystem::exists(one + "/figures/reach_bound_cdf.png"));
  EXPECT_NE(page.find("NOT MET"), std::string::npos);
  const cv::Mat map = cv::imread(one + "/figures/start_map.png");
  ASSERT_FALSE(map.empty());
  int marked = 0;  // pixels in the success green or the failure red of the markers
  for (int y = 0; y < map.rows; ++y)
    for (int x = 0; x < map.cols; ++x) {
      const cv::Vec3b p = map.at<cv::Vec3b>(y, x);
      const bool green = std::abs(p[0] - 60) < 30 && std::abs(p[1] - 150) < 30 && std::abs(p[2] - 40) < 30;
      const bool red = std::abs(p[0] - 40) < 30 && std::abs(p[1] - 40) < 30 && std::abs(p[2] - 200) < 30;
      marked += green || red;
    }
  EXPECT_GT(marked, 6 * 10) << "six samples' markers";
  EXPECT_TRUE(std::filesystem::exists(one + "/worst/logs_" + std::to_string(io::read_json_file(one + "/campaign.json")["worst"][0]["index"].get<long>()) + "/follower.log"));

  // Replay sample 3 with hfc-fly from the scenario the campaign writes for it.
  const std::string sc = one + "/sample_3.json";
  shell(std::string(HFC_CAMPAIGN_EXE) + " scenario " + spec + " --gains " + gain_set_file() + " --sample 3 --out " + sc, rc);
  ASSERT_EQ(rc, 0);
  shell(std::string(HFC_FLY_EXE) + " run " + sc + " --gains " + gain_set_file() + " --development-keys --out " + one + "/replay", rc);
  ASSERT_EQ(rc, 0);
  const auto summary = io::read_json_file(one + "/replay/summary.json");
  const auto rows = io::read_json_file(one + "/samples.json")["rows"];
  EXPECT_EQ(summary["vehicles"][1]["min_true_separation_m"].get<double>(), rows[3]["min_true_separation_m"].get<double>());

  if (std::string(HFC_MPIEXEC).empty()) GTEST_SKIP() << "built without MPI (scripts/install-deps.sh installs OpenMPI)";
  const std::string mpi = shell(std::string(HFC_MPIEXEC) + " --allow-run-as-root --oversubscribe -np 2 " + HFC_CAMPAIGN_EXE + " " + spec + " --gains " +
                                    gain_set_file() + " --out " + ranks + " --threads 1",
                                rc);
  EXPECT_EQ(rc, 1) << mpi;
  EXPECT_TRUE(std::filesystem::exists(ranks + "/samples.rank0.jsonl")) << mpi;
  EXPECT_TRUE(std::filesystem::exists(ranks + "/samples.rank1.jsonl")) << mpi;
  EXPECT_EQ(read(one + "/campaign.json"), read(ranks + "/campaign.json")) << mpi;
  EXPECT_EQ(read(one + "/samples.csv"), read(ranks + "/samples.csv"));
}

}  // namespace
}  // namespace hfc::campaign
