// The time-to-ring-1 bound of the abstraction: exact on hand-made fields,
// never below the integrated field over random tables, the supervisor's paths
// summed, loops and dead ends named, and the refusals; in 3-D never below a
// constant field's flight to confirmation, and the polar axis's limit.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <type_traits>

#include "analysis/reach_time.hpp"
#include "analysis/random_vertex_values.hpp"
#include "synthesis/formation/cell_controllers.hpp"
#include "synthesis/formation/vertex_optimiser.hpp"

namespace hfc::formation {
namespace {

// A partition's optimised table, its cell graph and the thesis's supervisor over it.
template <class Table>
struct Case {
  Table table;
  des::CellGraph graph;
  des::DecisionTable supervisor;
  explicit Case(Table t) : table(std::move(t)), graph(des::cell_graph(table.partition)), supervisor(des::decision_table(des::formation_closed_loop(graph))) {}
};
using ReachCase = Case<VertexTable>;

// A small partition (15 m, 3 rings, 20 sectors of 18 degrees as in Section 5.4).
const ReachCase& small_case() {
  static const ReachCase c(optimise_vertex_table(PolarPartition(15, 3, 20, CountConvention::Cells), VelocityBound{VelocityBound::Kind::Ball, 1.0}, VertexOptions{}));
  return c;
}

// A feasible entry whose vertex values are all u (2-D or 3-D, by the cell's index).
template <class Cell, class Label, class Vector>
auto constant_entry(const Cell& c, Label l, const Vector& u) {
  std::conditional_t<std::is_same_v<Cell, CellIndex>, CellLabelEntry, CellLabelEntry3> e;
  e.cell = c, e.label = l, e.feasible = true;
  e.u.fill(u);
  return e;
}

TEST(ReachTime, AConstantInwardFieldLeavesWithinTheCellsRadialExtentOverItsSpeed) {
  const PolarPartition p(15, 3, 20, CountConvention::Cells);
  const CellIndex c{3, 2};  // r in [10, 15], theta in [18, 36] deg: mid-angle 27 deg, on the direction grid
  const double mid = p.theta(2) + 0.5 * p.sector_width(), speed = 0.8;
  const Eigen::Vector2d inward = -speed * Eigen::Vector2d(std::cos(mid), std::sin(mid));
  const EntryExitTime t = entry_exit_time(p, constant_entry(c, ControlLabel::CrMinus, inward), 0);
  // Along the mid-direction the cell spans from r_2 cos(9 deg) to r_3; no direction does better for a field along it.
  const double expected = (15 - 10 * std::cos(0.5 * p.sector_width())) / speed;
  EXPECT_NEAR(t.in_cell_s, expected, 1e-9);
  EXPECT_DOUBLE_EQ(t.confirmed_s, t.in_cell_s);  // no band: the crossing is confirmed at the edge
  // A band of 1 m past the inner edge: the box reaches r = 9 m.
  const EntryExitTime b = entry_exit_time(p, constant_entry(c, ControlLabel::CrMinus, inward), 1.0);
  EXPECT_NEAR(b.confirmed_s, (15 - 9 * std::cos(0.5 * p.sector_width())) / speed, 1e-9);
  EXPECT_DOUBLE_EQ(b.in_cell_s, t.in_cell_s);
}

TEST(ReachTime, NoProgressNoBound) {
  const PolarPartition p(15, 3, 20, CountConvention::Cells);
  const CellIndex c{3, 2};
  // Values pointing apart (their convex hull holds 0): some point of the cell may stand still.
  CellLabelEntry apart = constant_entry(c, ControlLabel::CthetaPlus, Eigen::Vector2d::Zero());
  apart.u = {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0), Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1)};
  EXPECT_FALSE(std::isfinite(entry_exit_time(p, apart, 0).in_cell_s));
  // C0 exits nowhere.
  EXPECT_FALSE(std::isfinite(entry_exit_time(p, constant_entry(c, ControlLabel::C0, Eigen::Vector2d(1, 0)), 0).in_cell_s));
  // A band wider than the inner radius cannot be confirmed past a radial edge.
  const Eigen::Vector2d along(-std::sin(0.5), std::cos(0.5));
  const EntryExitTime wide = entry_exit_time(p, constant_entry(c, ControlLabel::CthetaPlus, along), 12.0);
  EXPECT_TRUE(std::isfinite(wide.in_cell_s));
  EXPECT_FALSE(std::isfinite(wide.confirmed_s));
}

double confirmed(const VertexTable& t, const CellIndex& c, ControlLabel l, double band) {
  for (const CellLabelEntry& e : t.entries)
    if (e.cell == c && e.label == l) return entry_exit_time(t.partition, e, band).confirmed_s;
  throw std::out_of_range("no entry");
}

TEST(ReachTime, TheOptimisedTableIsBoundedAndTheIntegratedFieldNeverExceedsTheBound) {
  const ReachCase& c = small_case();
  const ReachTimeBound r = reach_time_bound(c.supervisor, c.graph, c.table, 0.5, 0.5, 0.3, Eigen::Vector2d(-8, 0));
  EXPECT_TRUE(r.certified()) << r.unbounded << " " << r.first_over;
  EXPECT_EQ(r.starts, 40);  // rings 2 and 3
  EXPECT_EQ(static_cast<int>(r.by_start.size()), 40);
  EXPECT_EQ(r.simulated, 9 * r.entries);
  EXPECT_GT(r.tightest_ratio, 0.5);  // B comes near A somewhere: the bound is not loose by orders
  EXPECT_LE(r.tightest_ratio, 1.0);
  // The worst start is where the leader is in the way (R(2,11) holds (-8, 0)): the alarm turns it first.
  EXPECT_EQ(r.worst_start, "R(3,11)");
  EXPECT_EQ(r.worst_path.rfind("R(3,11) C > R(3,11) Ctheta+ > ", 0), 0u) << r.worst_path;
}

// The paths summed: each commanded field its band-widened time, each detection into a region outside ring 1
// tau_d + Delta t; where the alarm may come on entry, the longer of the two continuations.
TEST(ReachTime, TheBoundSumsTheSupervisorsPathEntryByEntry) {
  const ReachCase& c = small_case();
  const double tau = 0.5, dt = 0.75, band = 0.3, switch_cost = tau + dt;
  const ReachTimeBound r = reach_time_bound(c.supervisor, c.graph, c.table, tau, dt, band, Eigen::Vector2d(-8, 0));
  ASSERT_TRUE(r.certified());
  using L = ControlLabel;
  // No alarm in sector 1 (the leader is in sector 11): straight in.
  EXPECT_NEAR(r.by_start.at("R(3,1)"), confirmed(c.table, {3, 1}, L::CrMinus, band) + switch_cost + confirmed(c.table, {2, 1}, L::CrMinus, band), 1e-9);
  EXPECT_NEAR(r.by_start.at("R(2,1)"), confirmed(c.table, {2, 1}, L::CrMinus, band), 1e-9);
  // In sector 11 outside the leader's ring the alarm may come: turn, then in through sector 12.
  const double straight = confirmed(c.table, {3, 11}, L::CrMinus, band) + switch_cost + r.by_start.at("R(2,11)");
  const double turned = confirmed(c.table, {3, 11}, L::CthetaPlus, band) + switch_cost + confirmed(c.table, {3, 12}, L::CrMinus, band) + switch_cost +
                        confirmed(c.table, {2, 12}, L::CrMinus, band);
  EXPECT_NEAR(r.by_start.at("R(3,11)"), std::max(straight, turned), 1e-9);
  // The leader beyond the horizon raises no alarm: R(3,11) goes straight in like any other.
  const ReachTimeBound far = reach_time_bound(c.supervisor, c.graph, c.table, tau, dt, band, Eigen::Vector2d(-40, 0));
  EXPECT_NEAR(far.by_start.at("R(3,11)"), straight, 1e-9);
  EXPECT_EQ(far.worst_path.find(" C "), std::string::npos) << far.worst_path;
}

// A: any direction with progress bounds the exit time; B integrates the flown field (the clamped
// interpolation). Over random tables (every vertex value drawn in the ball among those meeting its entry's
// conditions, exit conditions included) B never stays longer than A's bound, and Theorem 3's conditions
// always leave A a direction. Past the exit edge the flown field keeps the edge's values (a convex
// combination of the cell's), so the band changes the region, not the field: every table stays bounded
// with it, and no bound is shorter than without it. (Before the analysis modelled the flight module's
// clamping it integrated the multi-affine extrapolation, which may turn back past the edge, and refused
// tables the vehicle flies through.)
TEST(ReachTime, PropertyTheIntegratedFieldNeverOutlastsTheBoundOverRandomTables) {
  std::mt19937 rng(20261224);
  int bounded[2] = {0, 0};
  for (int draw = 0; draw < 12; ++draw) {
    ReachCase c = small_case();
    testing::randomise_vertex_values(c.table, rng, true, 400);
    double without_band = 0;
    for (int k : {0, 1}) {
      const double band = 0.5 * k;
      const ReachTimeBound r = reach_time_bound(c.supervisor, c.graph, c.table, 0.5, 0.5, band, Eigen::Vector2d(-8, 0), 360);
      ASSERT_EQ(r.simulated_over, 0) << "draw " << draw << ", band " << band << ": " << r.first_over;
      EXPECT_GT(r.simulated, 0);
      EXPECT_LE(r.tightest_ratio, 1.0);
      bounded[k] += r.certified();
      if (k == 0) without_band = r.bound_s;
      else EXPECT_GE(r.bound_s, without_band) << "draw " << draw;
    }
  }
  EXPECT_EQ(bounded[0], 12);
  EXPECT_EQ(bounded[1], 12);
}

// The band's region, flown: R(3,2) Cr- with its inner values cut to 5 % still points inward at the inner
// edge; the extrapolation past it (lambda_r < 0) points back out, the flown field keeps the edge's inward
// values, so the crossing is confirmed, within the bound, by integration too.
TEST(ReachTime, PastTheExitEdgeTheFlownFieldKeepsTheEdgesValues) {
  const PolarPartition p(15, 3, 20, CountConvention::Cells);
  const CellIndex c{3, 2};
  CellLabelEntry e = constant_entry(c, ControlLabel::CrMinus, Eigen::Vector2d::Zero());
  for (int m = 0; m < 4; ++m) {
    const Eigen::Vector2d v = p.vertex(c, m), radial = v.normalized(), along(-radial.y(), radial.x());
    e.u[static_cast<std::size_t>(m)] = (m & 1) ? Eigen::Vector2d(-0.9 * radial + 0.1 * along) : Eigen::Vector2d(-0.05 * radial + 0.01 * along);
  }
  const double band = 1.0;
  const Eigen::Vector2d past = p.vertex(c, 0) * (1 - 0.5 * band / p.r(3));  // half the band past the inner edge
  EXPECT_GT(interpolate(p, c, e.u, past).dot(past), 0);        // the extrapolation points back out
  EXPECT_LT(interpolate_flown(p, c, e.u, past).dot(past), 0);  // what flies points in
  const EntryExitTime t = entry_exit_time(p, e, band);
  ASSERT_TRUE(std::isfinite(t.confirmed_s));
  EXPECT_GE(t.confirmed_s, t.in_cell_s);
  // From the inner edge, the band's 1 m at the edge's inward speed (at most 0.051 m/s) takes longer than 19 s:
  // a bound below that could not be one.
  EXPECT_GT(t.confirmed_s, band / 0.051);
  // Flown from the middle of the cell until the estimate is the band past it (Euler, 10 ms).
  Eigen::Vector2d x = p.vertex(c, 0) * (p.r(3) + 0.5 * p.ring_width()) / p.r(3);
  x = Eigen::Rotation2Dd(0.5 * p.sector_width()) * x;
  double flown = 0;
  while (p.distance_to_cell(c, x) < band && flown < 2 * t.confirmed_s) x += 0.01 * interpolate_flown(p, c, e.u, x), flown += 0.01;
  EXPECT_GT(flown, band / 0.051);
  EXPECT_LE(flown, t.confirmed_s);
}

// A loop the supervisor can run round outside ring 1 leaves the bound infinite, named: a hand-made table
// that turns a follower to and fro between R(2,1) and R(2,2) (nonblocking, say, through a ring-1 exit it
// never takes, is not enough: every path must end).
TEST(ReachTime, ALoopOutsideRingOneIsNamedAndLeavesTheBoundInfinite) {
  const ReachCase& c = small_case();
  des::DecisionTable t;
  t.states = 4, t.events = 4;
  t.state_names = {"R(2,1)|turn", "moving+", "R(2,2)|back", "moving-"};
  t.event_names = {"Ctheta+", "Ctheta-", "d(R(2,1)>R(2,2))", "d(R(2,2)>R(2,1))"};
  t.controllable = {true, true, false, false};
  t.offset = {0, 1, 2, 3, 4};
  t.edge_event = {0, 2, 1, 3};
  t.edge_next = {1, 2, 3, 0};
  t.command = {0, -1, 1, -1};
  t.initial = {0};
  const ReachTimeBound r = reach_time_bound(t, c.graph, c.table, 0.5, 0.5, 0.3, Eigen::Vector2d(-40, 0));
  EXPECT_FALSE(r.certified());
  EXPECT_FALSE(std::isfinite(r.bound_s));
  EXPECT_NE(r.unbounded.find("can loop outside ring 1 through R(2,1)|turn"), std::string::npos) << r.unbounded;
  // The same table cut open after R(2,2)'s command: a dead end outside ring 1, named too.
  t.offset = {0, 1, 2, 3, 3};
  t.edge_event = {0, 2, 1};
  t.edge_next = {1, 2, 3};
  const ReachTimeBound dead = reach_time_bound(t, c.graph, c.table, 0.5, 0.5, 0.3, Eigen::Vector2d(-40, 0));
  EXPECT_FALSE(dead.certified());
  EXPECT_NE(dead.unbounded.find("the state moving- has no move outside ring 1"), std::string::npos) << dead.unbounded;
}

TEST(ReachTime, RefusesBadArguments) {
  const ReachCase& c = small_case();
  const Eigen::Vector2d leader(-40, 0);
  EXPECT_THROW(reach_time_bound(c.supervisor, c.graph, c.table, -0.1, 0.5, 0.3, leader), std::invalid_argument);
  EXPECT_THROW(reach_time_bound(c.supervisor, c.graph, c.table, 0.5, NAN, 0.3, leader), std::invalid_argument);
  EXPECT_THROW(reach_time_bound(c.supervisor, c.graph, c.table, 0.5, 0.5, -1, leader), std::invalid_argument);
  EXPECT_THROW(reach_time_bound(c.supervisor, c.graph, c.table, 0.5, 0.5, 0.3, Eigen::Vector2d(NAN, 0)), std::invalid_argument);
  des::CellGraph other = des::cell_graph(PolarPartition(15, 2, 20, CountConvention::Cells));
  EXPECT_THROW(reach_time_bound(c.supervisor, other, c.table, 0.5, 0.5, 0.3, leader), std::invalid_argument);
  EXPECT_THROW(entry_exit_time(c.table.partition, c.table.entries.front(), 0.3, 2), std::invalid_argument);
}


// 3-D (Theorems 6-7) on a small spherical partition: 15 m, 3 rings, 8 sectors, 4 cones.
using ReachCase3 = Case<VertexTable3>;
const ReachCase3& small_case_3d() {
  static const ReachCase3 c(
      optimise_vertex_table_3d(SphericalPartition(15, 3, 8, 4, CountConvention::Cells), VelocityBound{VelocityBound::Kind::Ball, 1.0}, VertexOptions{}));
  return c;
}

// A constant field u from a grid of starts: how long until the estimate is confirmed out of the cell (the
// detector's own distance, SphericalPartition::distance_to_cell, at least b past the exit facet), or it has
// left through another facet (out of the model: the bound's box ends there too). Marched at 1 ms.
double longest_flown(const SphericalPartition& p, const SphericalCellIndex& c, Facet exit, const Eigen::Vector3d& u, double b, double limit_s) {
  const double w = p.r(2) - p.r(1), sector = p.theta(2) - p.theta(1), cone = p.phi(2) - p.phi(1), step = 1e-3;
  double longest = 0;
  for (double lr : {0.02, 0.5, 0.98})
    for (double lt : {0.02, 0.5, 0.98})
      for (double lp : {0.02, 0.5, 0.98}) {
        Eigen::Vector3d x = SphericalPartition::cartesian(p.r(c.ring) + lr * w, p.theta(c.sector) + lt * sector, p.phi(c.cone) + lp * cone);
        double t = 0;
        for (; t < limit_s; t += step, x += step * u) {
          const Eigen::Vector3d l = p.local_coordinates(c, x);
          // Which facets is x past? exit_at: the exit facet's coordinate and side.
          const int axis = exit == Facet::RPlus || exit == Facet::RMinus ? 0 : exit == Facet::ThetaPlus || exit == Facet::ThetaMinus ? 1 : 2;
          const bool high = exit == Facet::RPlus || exit == Facet::ThetaPlus || exit == Facet::PhiPlus;
          bool past_other = false;
          for (int k = 0; k < 3; ++k)
            if (l(k) < 0 || l(k) > 1) past_other |= k != axis || (l(k) > 1) != high;
          if (past_other || p.distance_to_cell(c, x) >= b) break;
        }
        longest = std::max(longest, t);
      }
  return longest;
}

// Property: the bound (A) is never shorter than a constant field's flight to confirmation, over random cells
// (the axis cells among them), directions and exit labels, with and without a band: an extent too small
// anywhere on the sphere would show here.
TEST(ReachTime3d, PropertyAConstantFieldIsNeverConfirmedLaterThanTheBound) {
  const SphericalPartition p(15, 3, 8, 4, CountConvention::Cells);
  std::mt19937 rng(24);
  std::uniform_int_distribution<int> ring(2, 3), sector(1, 8), cone(1, 4), label(1, 6);
  std::normal_distribution<double> n(0, 1);
  int bounded = 0;
  for (int draw = 0; draw < 60; ++draw) {
    const SphericalCellIndex c{ring(rng), sector(rng), cone(rng)};
    const Label3 l = kAllLabels3[static_cast<std::size_t>(label(rng))];
    if (!label_allowed(p, c, l)) continue;
    const Eigen::Vector3d u = 0.8 * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    for (double b : {0.0, 0.4}) {
      const EntryExitTime a = entry_exit_time(p, constant_entry(c, l, u), b, 400);
      if (!std::isfinite(a.confirmed_s)) continue;
      ++bounded;
      EXPECT_GE(a.confirmed_s, a.in_cell_s);
      EXPECT_LE(longest_flown(p, c, *exit_facet(l), u, b, 2 * a.confirmed_s + 1), a.confirmed_s + 2e-3)
          << des::region_name(c) << " " << to_string(l) << " band " << b << " u " << u.transpose();
    }
  }
  EXPECT_GT(bounded, 40);  // a constant field has a bound along itself wherever the band can be reached
}

TEST(ReachTime3d, NearThePolarAxisASectorCrossingCannotBeConfirmed) {
  const SphericalPartition p(15, 3, 8, 4, CountConvention::Cells);
  const Eigen::Vector3d along = SphericalPartition::cartesian(1, p.theta(2) + 0.5 * (p.theta(3) - p.theta(2)), 0.5 * p.phi(2)) -
                                SphericalPartition::cartesian(1, p.theta(1) + 0.5 * (p.theta(2) - p.theta(1)), 0.5 * p.phi(2));
  // The top cone touches the axis: within the band of it every sector's wedge is, so Ctheta+ has no confirmed time.
  const EntryExitTime top = entry_exit_time(p, constant_entry(SphericalCellIndex{2, 1, 1}, Label3::CthetaPlus, along.normalized()), 0.4);
  EXPECT_TRUE(std::isfinite(top.in_cell_s));
  EXPECT_FALSE(std::isfinite(top.confirmed_s));
  // In the next cone it has (r_2 sin(45 deg) = 3.5 m > 0.4 m); and moving off the axis is confirmed anywhere.
  EXPECT_TRUE(std::isfinite(entry_exit_time(p, constant_entry(SphericalCellIndex{2, 1, 2}, Label3::CthetaPlus, along.normalized()), 0.4).confirmed_s));
  const Eigen::Vector3d down = SphericalPartition::cartesian(1, p.theta(1) + 0.5 * (p.theta(2) - p.theta(1)), p.phi(2));
  EXPECT_TRUE(std::isfinite(entry_exit_time(p, constant_entry(SphericalCellIndex{2, 1, 1}, Label3::CphiPlus, down), 0.4).confirmed_s));
}

TEST(ReachTime3d, TheOptimisedTableIsBoundedItsPathsSummedAndTheIntegratedFieldNeverExceedsTheBound) {
  const ReachCase3& c = small_case_3d();
  const Eigen::Vector3d leader = SphericalPartition::cartesian(8, 0.3, 1.2);  // in ring 2 of R(2,1,2): the alarm is raised in ring 3 there
  const ReachTimeBound r = reach_time_bound(c.supervisor, c.graph, c.table, 0.5, 0.5, 0.4, leader, 600);
  ASSERT_TRUE(r.certified()) << r.unbounded << " " << r.first_over;
  EXPECT_EQ(r.starts, 64);  // rings 2 and 3
  EXPECT_EQ(r.simulated, 8 * r.entries);
  EXPECT_GT(r.tightest_ratio, 0.5);
  EXPECT_LE(r.tightest_ratio, 1.0);
  EXPECT_EQ(r.worst_start, "R(3,1,2)");
  EXPECT_EQ(r.worst_path.rfind("R(3,1,2) C > R(3,1,2) C", 0), 0u) << r.worst_path;
  // Far away, the leader raises no alarm: the path straight in, shorter.
  const ReachTimeBound far = reach_time_bound(c.supervisor, c.graph, c.table, 0.5, 0.5, 0.4, Eigen::Vector3d(0, 0, -40), 600);
  ASSERT_TRUE(far.certified());
  EXPECT_EQ(far.worst_path.find(" C "), std::string::npos) << far.worst_path;
  EXPECT_LT(far.by_start.at("R(3,1,2)"), r.by_start.at("R(3,1,2)"));
  // Straight in: a start's bound is its field's confirmed time, the crossing's tau_d + Delta t, and the next
  // region's bound (ring 2 into ring 1: no crossing cost).
  auto confirmed3 = [&](const SphericalCellIndex& cell) {
    for (const CellLabelEntry3& e : c.table.entries)
      if (e.cell == cell && e.label == Label3::CrMinus) return entry_exit_time(c.table.partition, e, 0.4, 600).confirmed_s;
    return -1.0;
  };
  EXPECT_NEAR(far.by_start.at("R(2,5,3)"), confirmed3({2, 5, 3}), 1e-9);
  EXPECT_NEAR(far.by_start.at("R(3,5,3)"), confirmed3({3, 5, 3}) + 1.0 + confirmed3({2, 5, 3}), 1e-9);
  EXPECT_THROW(reach_time_bound(c.supervisor, c.graph, c.table, 0.5, 0.5, -0.4, leader), std::invalid_argument);
  EXPECT_THROW(entry_exit_time(c.table.partition, c.table.entries.front(), 0.4, 4), std::invalid_argument);
}
}  // namespace
}  // namespace hfc::formation
