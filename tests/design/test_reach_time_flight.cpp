// The export's time-to-ring-1 bound (analysis/reach_time.hpp) against the flight
// module itself: the onboard formation interface of the exported Section 5.4
// set, flown on the abstraction it was designed for (the estimate the truth,
// the velocity the command, integrated at the 50 Hz tick) from random starts
// over the whole partition, must reach ring 1 within the bound the analysis
// gives for its start region: a second computation of the same claim, by the
// code that flies. The same for the 3-D formation_3d set, half its starts
// near the polar axis.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "analysis/reach_time.hpp"
#include "design/gain_set_reach_time.hpp"
#include "flight/formation_interface.hpp"
#include "flight_fixture.hpp"
#include "gain_set_fixture.hpp"
#include "synthesis/des/decision_table.hpp"

namespace hfc {
namespace {

constexpr double kTick = 0.02;  // the control tick

// One run of the follower's formation interface on the abstraction: the estimate the truth, the velocity the
// command, integrated at the tick, behind a leader on a line (the field is relative to it), from `start`
// (relative to the desired position: north, east, up) until ring 1 or limit_s.
struct AbstractionRun {
  double reached_s = -1;  ///< -1: not within limit_s
  int detections = 0, resynchronisations = 0;
};
AbstractionRun fly_on_the_abstraction(const flight::FormationGains& f, const Eigen::Vector3d& start, double limit_s) {
  flight::FormationInterface fi(f, flight::FormationOptions{});
  const Eigen::Vector3d leader0(0, 0, 60);
  flight::LeaderLink leader{true, 0, leader0, Eigen::Vector3d(1, 0.5, 0)};
  flight::StateEstimate own;
  own.position = leader0 + f.desired_offset_m + start;
  AbstractionRun run;
  for (int k = 0; k * kTick <= limit_s; ++k) {
    const double t = k * kTick;
    leader.time_s = own.time_s = t;
    leader.position = leader0 + t * leader.velocity;
    const flight::FormationInterface::Output out = fi.step(t, own, leader);
    run.detections += out.detection;
    run.resynchronisations = out.resynchronisations;
    if (out.ring == 1) {
      run.reached_s = t;
      break;
    }
    own.position += kTick * out.velocity;
  }
  return run;
}

TEST(ReachTimeInFlight, TheFormationInterfaceOnTheAbstractionReachesRingOneWithinTheBoundFromRandomStarts) {
  const GainSetCandidate& c = testing::flight_test_candidate();
  const flight::FormationGains& f = *testing::loaded_gain_set("flight_test_2d").vehicle("follower")->formation;
  ASSERT_TRUE(c.formation && c.formation->table);
  const des::DecisionTable table = des::decision_table(c.closed_loop);
  const formation::PolarPartition& p = c.formation->table->partition;
  const formation::ReachTimeBound r =
      formation::reach_time_bound(table, c.cells, *c.formation->table, f.tau_d_s, f.smoothing_s, f.detection_band_m, -f.desired_offset_m.head<2>());
  ASSERT_TRUE(r.certified()) << r.unbounded << r.first_over;

  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> radius(p.ring_width() * 1.02, p.horizon_radius() * 0.999), angle(-M_PI, M_PI);
  int flown = 0, in_model = 0;
  double worst_ratio = 0;
  for (int run = 0; run < 120; ++run) {
    const double rho = radius(rng), a = angle(rng);
    const Eigen::Vector2d start(rho * std::cos(a), rho * std::sin(a));
    const std::string start_region = des::region_name(p.cell_of(start));
    ASSERT_TRUE(r.by_start.count(start_region)) << start_region;
    const double bound = r.by_start.at(start_region);
    const AbstractionRun trip = fly_on_the_abstraction(f, Eigen::Vector3d(start.x(), start.y(), 0), 2 * bound + 10);
    ++flown;
    ASSERT_GE(trip.reached_s, 0) << "run " << run << " from " << start_region << " never reached ring 1";
    if (trip.resynchronisations > 0) continue;  // a crossing outside the model (e.g. through a vertex): not what the bound covers
    ++in_model;
    // The flight module decides at ticks: each confirmation may come up to one tick after the continuous time.
    EXPECT_LE(trip.reached_s, bound + kTick * (trip.detections + 1)) << "run " << run << " from " << start_region;
    worst_ratio = std::max(worst_ratio, trip.reached_s / bound);
  }
  EXPECT_EQ(flown, 120);
  EXPECT_GE(in_model, 110);  // the property was exercised on runs the bound covers
  std::printf("ReachTimeInFlight: %d of %d runs in the model, longest flown time %.0f %% of its start's bound; bound %.1f s from %s\n", in_model,
              flown, 100 * worst_ratio, r.bound_s, r.worst_start.c_str());
}


// The same in 3-D, on the formation_3d set (Section 4.6.4's spherical partition): random starts over the whole
// sphere, half of them within 17 degrees of the polar axis, where every sector meets and the detector cannot
// tell sectors apart within the band (the bound leaves out no path through there: it needs none).
TEST(ReachTimeInFlight, InThreeDimensionsTooFromStartsNearThePolarAxis) {
  const GainSetCandidate c = build_gain_set_candidate(load_gain_set_spec(testing::data_path("gainsets/formation_3d.json")));
  const flight::FormationGains& f = *testing::loaded_gain_set("formation_3d").vehicle("follower")->formation;
  ASSERT_TRUE(c.formation && c.formation->table3);
  const des::DecisionTable table = des::decision_table(c.closed_loop);
  const formation::SphericalPartition& p = c.formation->table3->partition;
  const Eigen::Vector3d leader_ned(-f.desired_offset_m.x(), -f.desired_offset_m.y(), f.desired_offset_m.z());
  const formation::ReachTimeBound r = formation::reach_time_bound(table, c.cells, *c.formation->table3, f.tau_d_s, f.smoothing_s, f.detection_band_m, leader_ned);
  ASSERT_TRUE(r.certified()) << r.unbounded << r.first_over;
  // The exported set carries the same verdict (the export's check, the leader where the set's offset puts it).
  const flight::GainSet& exported = testing::loaded_gain_set("formation_3d");
  const auto check = std::find_if(exported.validation.begin(), exported.validation.end(),
                                  [](const flight::ValidationItem& v) { return v.check == "formation: time to ring 1 bounded (abstraction)"; });
  ASSERT_NE(check, exported.validation.end());
  EXPECT_TRUE(check->passed);
  char within[64];
  std::snprintf(within, sizeof within, "within %.1f s from every start (worst from %s", r.bound_s, r.worst_start.c_str());
  EXPECT_NE(check->figure.find(within), std::string::npos) << within << " in " << check->figure;
  EXPECT_NE(check->figure.find("leader " + des::region_name(p.cell_of(leader_ned))), std::string::npos) << check->figure;

  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> radius(p.r(2) * 1.02, p.horizon_radius() * 0.999), angle(-M_PI, M_PI), near_axis(0, 0.3), polar(0, M_PI);
  int flown = 0, in_model = 0, near = 0;
  double worst_ratio = 0;
  for (int run = 0; run < 80; ++run) {
    const bool close = run % 2 == 0;
    const double rho = radius(rng), a = angle(rng), ph = close ? (run % 4 == 0 ? near_axis(rng) : M_PI - near_axis(rng)) : polar(rng);
    const Eigen::Vector3d start = formation::SphericalPartition::cartesian(rho, a, ph);  // NED, partition frame
    const std::string start_region = des::region_name(p.cell_of(start));
    ASSERT_TRUE(r.by_start.count(start_region)) << start_region;
    const double bound = r.by_start.at(start_region);
    const AbstractionRun trip = fly_on_the_abstraction(f, Eigen::Vector3d(start.x(), start.y(), -start.z()), 2 * bound + 10);
    ++flown;
    ASSERT_GE(trip.reached_s, 0) << "run " << run << " from " << start_region << " never reached ring 1";
    if (trip.resynchronisations > 0) continue;
    ++in_model;
    near += close;
    EXPECT_LE(trip.reached_s, bound + kTick * (trip.detections + 1)) << "run " << run << " from " << start_region;
    worst_ratio = std::max(worst_ratio, trip.reached_s / bound);
  }
  EXPECT_EQ(flown, 80);
  EXPECT_GE(in_model, 72);
  EXPECT_GE(near, 36);  // the starts near the axis were flown in the model too
  std::printf("ReachTimeInFlight 3-D: %d of %d runs in the model (%d near the axis), longest flown time %.0f %% of its start's bound\n", in_model, flown,
              near, 100 * worst_ratio);
}


// The bound recomputed from each shipped set as the vehicle loads it (design/gain_set_reach_time.hpp: the
// loader's supervisor table and vertex values, not the design's objects) is the figure the export sealed.
TEST(ReachTimeFromTheLoadedSet, EveryShippedFormationSetGivesTheExportsBound) {
  int judged = 0;
  for (const char* name : {"flight_test_2d", "flight_test_2d_accel", "simulation_2d", "wedge_4", "ring_8", "formation_3d"}) {
    SCOPED_TRACE(name);
    const flight::GainSet& g = testing::loaded_gain_set(name);
    const auto check = std::find_if(g.validation.begin(), g.validation.end(),
                                    [](const flight::ValidationItem& v) { return v.check == "formation: time to ring 1 bounded (abstraction)"; });
    ASSERT_NE(check, g.validation.end());
    double worst = 0;
    std::string worst_start;
    for (const flight::VehicleGains& v : g.vehicles) {
      if (!v.formation) continue;
      const formation::ReachTimeBound r = reach_time_bound_of(*v.formation, v.formation->desired_offset_m);
      ASSERT_TRUE(r.certified()) << v.id << ": " << r.unbounded << r.first_over;
      if (r.bound_s > worst) worst = r.bound_s, worst_start = r.worst_start;
      ++judged;
    }
    char within[80];
    std::snprintf(within, sizeof within, "within %.4g s from every start (worst from %s", worst, worst_start.c_str());
    EXPECT_NE(check->figure.find(within), std::string::npos) << within << " in " << check->figure;
  }
  EXPECT_EQ(judged, 16);  // every follower of the six sets (the wedge 4, the ring 8)
}

}  // namespace
}  // namespace hfc
