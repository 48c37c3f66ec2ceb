// The formation interface layer's detector (flight/formation_interface.hpp):
// its hysteresis against GPS error, on the Section 5.4 gain set (10 rings of
// 5 m, 20 sectors, tau_d = 0.5 s, detection band 1.16 m).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "flight/formation_interface.hpp"
#include "flight_fixture.hpp"

namespace hfc::flight {
namespace {

// A leader hovering at 10 m, heard.
LeaderLink hovering_leader() {
  LeaderLink leader;
  leader.received = true;
  leader.position << 0, 0, 10;
  return leader;
}

// The estimate at polar coordinates (r, theta) from the desired position.
StateEstimate at_polar(const FormationGains& f, const LeaderLink& leader, double r, double theta) {
  StateEstimate own;
  own.position = leader.position + f.desired_offset_m + r * Eigen::Vector3d(std::cos(theta), std::sin(theta), 0);
  return own;
}

// Flies the interface at 50 Hz with the leader fixed and the estimate at
// radius r(t) from the desired position, in the middle of sector 1 (where
// r = 10 m is the edge between rings 3 and 2); returns the detections' times.
template <class Radius>
std::vector<double> detection_times(const FormationGains& f, double duration_s, Radius r) {
  FormationInterface fi(f, FormationOptions{});
  LeaderLink leader;
  leader.received = true;
  leader.position << 0, 0, 10;
  const double mid = 0.5 * 2 * M_PI / 20;
  std::vector<double> out;
  for (int k = 0; k * 0.02 <= duration_s + 1e-9; ++k) {
    const double t = k * 0.02;
    leader.time_s = t;
    StateEstimate own;
    own.position = leader.position + f.desired_offset_m + r(t) * Eigen::Vector3d(std::cos(mid), std::sin(mid), 0);
    if (fi.step(t, own, leader).detection) out.push_back(t);
  }
  return out;
}

TEST(FormationInterface, GpsErrorAcrossAnEdgeConfirmsNothingInsideTheDetectionBand) {
  FormationGains f = *testing::loaded_gain_set("flight_test_2d").vehicle("follower")->formation;
  ASSERT_NEAR(f.detection_band_m, 1.16, 0.005);  // the spec's 3 sigma of the error's change over tau_d
  // To and fro across the edge, 1 s on each side (longer than tau_d), 0.8 m deep: inside the band.
  auto wander = [](double t) { return std::fmod(t, 2.0) < 1.0 ? 10.3 : 9.2; };
  EXPECT_TRUE(detection_times(f, 10, wander).empty());
  // The thesis's detector (no band) confirms every visit and every return.
  FormationGains thesis = f;
  thesis.detection_band_m = 0;
  EXPECT_EQ(detection_times(thesis, 10, wander).size(), 9u);  // 5 visits and 4 returns, each tau_d after its crossing
  // A real crossing: 0.8 m in for 2 s (nothing), then 1.3 m in: confirmed at once, tau_d having passed.
  const std::vector<double> t = detection_times(f, 6, [](double t) { return t < 1 ? 10.3 : t < 3 ? 9.2 : 8.7; });
  ASSERT_EQ(t.size(), 1u);
  EXPECT_NEAR(t[0], 3.0, 1e-9);
  // And tau_d still holds: a jump straight past the band is confirmed tau_d after the crossing, not before.
  const std::vector<double> jump = detection_times(f, 3, [](double t) { return t < 1 ? 10.3 : 8.0; });
  ASSERT_EQ(jump.size(), 1u);
  EXPECT_NEAR(jump[0], 1.0 + f.tau_d_s, 1e-9);
}

// A crossing near a vertex: commanded from R(3,s) into R(2,s), the estimate
// arrives the band past ring 3 but 0.5 m across the radial edge into R(2,s+1),
// within the band of R(2,s). The band that keeps GPS error from confirming a
// crossing keeps it from naming the neighbour too: R(2,s) is entered, in the
// supervisor's model. The thesis's detector (no band) names R(2,s+1), which
// the supervisor did not expect, and restarts it there. Beyond the band the
// estimate's cell is taken (and counted off the model), as before.
struct CornerArrival {
  FormationInterface::Output arrived, later;
  int commanded_cell = -1;
};
CornerArrival arrive_near_a_vertex(const FormationGains& f, double across_m) {
  const formation::PolarPartition p(f.R_m, f.n_r, f.n_theta, formation::parse_count_convention(f.convention));
  const int S = p.sectors();
  FormationInterface fi(f, FormationOptions{});
  LeaderLink leader = hovering_leader();
  auto at = [&](double r, double theta) { return at_polar(f, leader, r, theta); };
  CornerArrival out;
  // Find a sector of ring 3 whose start commands Cr- (into ring 2, the same sector).
  int sector = 0;
  FormationInterface::Output o;
  for (int j = 1; j <= S && sector == 0; ++j) {
    FormationInterface probe(f, FormationOptions{});
    o = probe.step(0, at(12.5, p.theta(j) + 0.5 * p.sector_width()), leader);
    if (f.labels[static_cast<std::size_t>(o.label)] == "Cr-") sector = j;
  }
  if (sector == 0) return out;
  out.commanded_cell = S + sector - 1;
  double t = 0;
  o = fi.step(t, at(12.5, p.theta(sector) + 0.5 * p.sector_width()), leader);
  const double r = 10 - f.detection_band_m - 0.3;  // the band past ring 3
  const double theta = p.theta(sector + 1) + std::asin(across_m / r);  // across_m over the edge into sector + 1
  while (!o.detection && t < 2) t += 0.02, leader.time_s = t, o = fi.step(t, at(r, theta), leader);
  out.arrived = o;
  for (int k = 0; k < 100; ++k) t += 0.02, leader.time_s = t, out.later = fi.step(t, at(r, theta), leader);  // 2 s there
  return out;
}

TEST(FormationInterface, ACrossingNearAVertexEntersTheExpectedCellWithinTheBand) {
  const FormationGains& f = *testing::loaded_gain_set("flight_test_2d").vehicle("follower")->formation;
  ASSERT_GT(f.detection_band_m, 0.5 + 0.1);
  const CornerArrival near = arrive_near_a_vertex(f, 0.5);
  ASSERT_GE(near.commanded_cell, 0) << "no ring-3 start commands Cr-";
  ASSERT_TRUE(near.arrived.detection);
  EXPECT_EQ(near.arrived.cell, near.commanded_cell);
  EXPECT_EQ(near.arrived.resynchronisations, 0);
  // Held there, 0.5 m inside the neighbour: within the band of the entered cell, so nothing more is confirmed.
  EXPECT_EQ(near.later.cell, near.commanded_cell);
  EXPECT_EQ(near.later.resynchronisations, 0);
  // The same arrival with the thesis's detector: the neighbour, off the model.
  FormationGains thesis = f;
  thesis.detection_band_m = 0;
  const CornerArrival bare = arrive_near_a_vertex(thesis, 0.5);
  ASSERT_TRUE(bare.arrived.detection);
  EXPECT_EQ(bare.arrived.cell, bare.commanded_cell + 1);
  EXPECT_EQ(bare.arrived.resynchronisations, 1);
  // Past the band across the edge: the estimate's own cell, off the model.
  const CornerArrival far = arrive_near_a_vertex(f, f.detection_band_m + 0.2);
  ASSERT_TRUE(far.arrived.detection);
  EXPECT_EQ(far.arrived.cell, far.commanded_cell + 1);
  EXPECT_EQ(far.arrived.resynchronisations, 1);
}

// Property: over random walks of the estimate (GPS-like jitter on a drift
// through the partition, 60 seeds of 40 s), every confirmed crossing leaves the
// estimate within the detection band of the cell confirmed (the verdicts'
// position uncertainty counts the band, docs/des.md), confirmations are at
// least tau_d apart, and one off the model is counted only when no cell the
// supervisor expected lay within the band.
TEST(FormationInterface, EveryConfirmedCellLiesWithinTheBandOfTheEstimate) {
  const FormationGains& f = *testing::loaded_gain_set("flight_test_2d").vehicle("follower")->formation;
  const formation::PolarPartition p(f.R_m, f.n_r, f.n_theta, formation::parse_count_convention(f.convention));
  const int S = p.sectors();
  std::mt19937 rng(7);
  std::normal_distribution<double> jitter(0, 0.25);
  std::uniform_real_distribution<double> uniform(-1, 1);
  int detections = 0, near_expected = 0;
  for (int seed = 0; seed < 60; ++seed) {
    FormationInterface fi(f, FormationOptions{});
    LeaderLink leader;
    leader.received = true;
    leader.position << 0, 0, 10;
    Eigen::Vector2d x(uniform(rng) * 30, uniform(rng) * 30), drift(uniform(rng), uniform(rng));
    double last_detection = -1e9;
    int resyncs = 0;
    for (int k = 0; k <= 2000; ++k) {
      const double t = k * 0.02;
      leader.time_s = t;
      x += 0.02 * drift;
      if (x.norm() > 0.9 * f.R_m) drift = -0.5 * x.normalized();
      const Eigen::Vector2d est = x + Eigen::Vector2d(jitter(rng), jitter(rng));
      StateEstimate own;
      own.position = leader.position + f.desired_offset_m + Eigen::Vector3d(est.x(), est.y(), 0);
      const FormationInterface::Output o = fi.step(t, own, leader);
      ASSERT_GE(o.cell, 0);
      if (!o.detection) {
        EXPECT_EQ(o.resynchronisations, resyncs);
        continue;
      }
      ++detections;
      const formation::CellIndex c{o.cell / S + 1, o.cell % S + 1};
      const double d = p.distance_to_cell(c, est);
      EXPECT_LT(d, f.detection_band_m) << "seed " << seed << " t " << t;
      if (d > 0) ++near_expected;  // entered a cell the estimate is not in: the vertex rule
      EXPECT_GE(t - last_detection, f.tau_d_s - 1e-9);
      last_detection = t;
      EXPECT_LE(o.resynchronisations - resyncs, 1);
      if (o.resynchronisations > resyncs) EXPECT_EQ(d, 0) << "a restart is in the estimate's own cell";
      resyncs = o.resynchronisations;
    }
  }
  std::cout << detections << " confirmed crossings, " << near_expected << " of them into an expected cell the estimate was not in\n";
  EXPECT_GT(detections, 100);
  EXPECT_GT(near_expected, 0);  // the walks do reach the rule
}

// A mission's new offset (a reconfiguration) restarts the supervisor in the
// estimate's cell of the new frame at once: no detection delay, no
// resynchronisation counted, the new cell's own command. Before, the new
// offset waited tau_d, was then confirmed as a crossing the supervisor did not
// expect, and counted as an off-model detection.
TEST(FormationInterface, ANewOffsetRestartsTheSupervisorInTheNewFrame) {
  const FormationGains& f = *testing::loaded_gain_set("flight_test_2d").vehicle("follower")->formation;
  FormationInterface fi(f, FormationOptions{});
  LeaderLink leader;
  leader.received = true;
  leader.position << 0, 0, 10;
  StateEstimate own;
  own.position = leader.position + f.desired_offset_m + Eigen::Vector3d(1, 0.5, 0);  // ring 1 of the gain set's slot
  FormationInterface::Output o;
  for (int k = 0; k < 100; ++k) leader.time_s = k * 0.02, o = fi.step(k * 0.02, own, leader);
  ASSERT_EQ(o.ring, 1);
  // 2-D: the desired height is the leader's plus the offset's (the partition leaves it open).
  EXPECT_EQ(o.desired_height, 10 + f.desired_offset_m.z());
  // The same offset again changes nothing.
  fi.set_offset(f.desired_offset_m);
  leader.time_s = 2.0;
  const FormationInterface::Output same = fi.step(2.0, own, leader);
  EXPECT_EQ(same.supervisor_state, o.supervisor_state);
  // 22 m north: the estimate is now 21 m south of the new slot, in ring 5.
  fi.set_offset(f.desired_offset_m + Eigen::Vector3d(22, 0, 0));
  leader.time_s = 2.02;
  const FormationInterface::Output moved = fi.step(2.02, own, leader);
  EXPECT_EQ(moved.ring, 5);
  EXPECT_EQ(moved.cell / 20 + 1, 5);
  EXPECT_FALSE(moved.detection);
  EXPECT_EQ(moved.resynchronisations, 0);
  const int start = f.supervisor.initial_by_cell[static_cast<std::size_t>(moved.cell)];
  ASSERT_GE(f.supervisor.command[static_cast<std::size_t>(start)], 0);
  EXPECT_EQ(moved.label, f.supervisor.event_label[static_cast<std::size_t>(f.supervisor.command[static_cast<std::size_t>(start)])]);
  // Its command points north, towards the new slot: the Cr- field there.
  EXPECT_GT((moved.velocity - leader.velocity).x(), 0.1);
}

// Theorem 9's blend kept only where it starts inside the new entry's blocked facets: R(3,11) Cr- -> R(2,11) Cr-
// shares R(3,11)'s inner vertices, where the optimiser gave both cells one value. Planted at R(3,11)'s v0: a
// value inward and into the sector (inside R(2,11)'s conditions: blended from), or outward (a blend from it
// would push back across R(2,11)'s outer edge, no going back to ring 3: that vertex takes the new value).
struct SwitchAtVertex {
  Eigen::Vector3d shown, old_value, new_value;
  int cuts = 0;
};
SwitchAtVertex switch_into_ring_2(FormationGains f, bool outward) {
  const formation::PolarPartition p(f.R_m, f.n_r, f.n_theta, formation::parse_count_convention(f.convention));
  const std::size_t L = f.labels.size();
  const auto cr_minus = static_cast<std::size_t>(std::find(f.labels.begin(), f.labels.end(), "Cr-") - f.labels.begin());
  auto value = [&](int ring, int sector, int m) -> double* {
    const int entry = f.entry_of[static_cast<std::size_t>((ring - 1) * f.n_theta + sector - 1) * L + cr_minus];
    return &f.values[(static_cast<std::size_t>(entry) * f.vertices + static_cast<std::size_t>(m)) * static_cast<std::size_t>(f.dim)];
  };
  const Eigen::Vector2d corner = p.vertex({2, 11}, 1);  // = R(3,11)'s v0
  const Eigen::Vector2d radial = corner.normalized(), tangential(-radial.y(), radial.x());
  const Eigen::Vector2d planted = outward ? Eigen::Vector2d(0.5 * radial) : Eigen::Vector2d(-0.5 * radial + 0.1 * tangential);
  value(3, 11, 0)[0] = planted.x(), value(3, 11, 0)[1] = planted.y();
  SwitchAtVertex out;
  out.old_value = {value(3, 11, 0)[0], value(3, 11, 0)[1], 0};
  out.new_value = {value(2, 11, 1)[0], value(2, 11, 1)[1], 0};
  FormationInterface fi(f, FormationOptions{});
  LeaderLink leader;
  leader.received = true;
  leader.position << 0, 0, 10;
  const double mid = p.theta(11) + 0.5 * p.sector_width();
  auto at = [&](const Eigen::Vector2d& rel) {
    StateEstimate own;
    own.position = leader.position + f.desired_offset_m + Eigen::Vector3d(rel.x(), rel.y(), 0);
    return own;
  };
  double t = 0;
  FormationInterface::Output o = fi.step(t, at(12.5 * Eigen::Vector2d(std::cos(mid), std::sin(mid))), leader);
  EXPECT_EQ(o.cell, 2 * 20 + 10);
  while (!o.detection && t < 2) t += 0.02, leader.time_s = t, o = fi.step(t, at(7.5 * Eigen::Vector2d(std::cos(mid), std::sin(mid))), leader);
  EXPECT_EQ(o.cell, 20 + 10);
  EXPECT_EQ(f.labels[static_cast<std::size_t>(o.label)], "Cr-");
  t += 0.02, leader.time_s = t;
  o = fi.step(t, at(corner), leader);  // the field at the shared vertex, 0.02 s into the blend
  out.shown = o.velocity;
  out.cuts = o.blend_cuts;
  return out;
}

TEST(FormationInterface, ABlendThatWouldCrossABlockedEdgeStartsAtTheNewValue) {
  const FormationGains& f = *testing::loaded_gain_set("flight_test_2d").vehicle("follower")->formation;
  const SwitchAtVertex blended = switch_into_ring_2(f, false);
  EXPECT_EQ(blended.cuts, 0);
  // 0.02 s of a 0.5 s blend: still next to the old value.
  ASSERT_GT((blended.new_value - blended.old_value).norm(), 0.1);
  EXPECT_LT((blended.shown - blended.old_value).norm(), 0.1 * (blended.new_value - blended.old_value).norm());
  const SwitchAtVertex cut = switch_into_ring_2(f, true);
  EXPECT_EQ(cut.cuts, 1);
  EXPECT_LT((cut.shown - cut.new_value).norm(), 1e-12);
}

// A keep crossing through the centre, from R(1,1) to the opposite R(1,11): the centre is a vertex of both,
// with no condition the supervisor does not expect crossed, so its value blends. Planted exactly opposite,
// the blend has no shortest arc; the 2-D field turns within the plane (it turned through the vertical and
// commanded a climb of up to v_max, found by the switch-blend check's sampling).
TEST(FormationInterface, AnOppositeBlendIn2DStaysInThePlane) {
  FormationGains f = *testing::loaded_gain_set("flight_test_2d").vehicle("follower")->formation;
  const formation::PolarPartition p(f.R_m, f.n_r, f.n_theta, formation::parse_count_convention(f.convention));
  const std::size_t L = f.labels.size();
  const auto c0 = static_cast<std::size_t>(std::find(f.labels.begin(), f.labels.end(), "C0") - f.labels.begin());
  auto value = [&](int sector, int m) {
    const int entry = f.entry_of[static_cast<std::size_t>(sector - 1) * L + c0];
    return &f.values[(static_cast<std::size_t>(entry) * f.vertices + static_cast<std::size_t>(m)) * static_cast<std::size_t>(f.dim)];
  };
  for (int m : {0, 2}) value(1, m)[0] = -value(11, m)[0], value(1, m)[1] = -value(11, m)[1];
  FormationInterface fi(f, FormationOptions{});
  LeaderLink leader = hovering_leader();
  auto at = [&](double r, double theta) { return at_polar(f, leader, r, theta); };
  double t = 0;
  FormationInterface::Output o = fi.step(t, at(2.5, 0.5 * p.sector_width()), leader);
  ASSERT_EQ(o.cell, 0);
  while (!o.detection && t < 2) t += 0.02, leader.time_s = t, o = fi.step(t, at(2.5, M_PI + 0.5 * p.sector_width()), leader);
  ASSERT_EQ(o.cell, 10);
  ASSERT_EQ(f.labels[static_cast<std::size_t>(o.label)], "C0");
  EXPECT_EQ(o.blend_cuts, 0);
  for (int k = 1; k <= 10; ++k) {  // at the centre, through the blend (Delta t = 0.5 s)
    t += 0.02, leader.time_s = t;
    o = fi.step(t, at(0, 0), leader);
    EXPECT_EQ(o.velocity.z(), 0) << k;
    EXPECT_GT(o.velocity.head<2>().norm(), 0) << k;
  }
}

}  // namespace
}  // namespace hfc::flight
