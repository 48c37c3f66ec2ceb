// The switch-blend check (Theorem 9 against the abstraction): exact counts on
// hand-made cases, the argument the flight module relies on over random tables,
// and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "analysis/switch_blends.hpp"
#include "analysis/random_vertex_values.hpp"
#include "synthesis/formation/cell_controllers.hpp"
#include "synthesis/formation/vertex_optimiser.hpp"

namespace hfc::formation {
namespace {

struct BlendCase {
  VertexTable table;
  des::CellGraph graph;
  des::DecisionTable supervisor;
};

// A small partition (15 m, 3 rings) with the optimiser's table and the thesis's supervisor; 20 sectors
// (18 degrees) as in the Section 5.4 partition, or wider.
const BlendCase& small_case(int sectors = 20) {
  static std::map<int, BlendCase> made;
  auto it = made.find(sectors);
  if (it == made.end()) {
    const PolarPartition p(15, 3, sectors, CountConvention::Cells);
    BlendCase b{optimise_vertex_table(p, VelocityBound{VelocityBound::Kind::Ball, 1.0}, VertexOptions{}), des::cell_graph(p), {}};
    b.supervisor = des::decision_table(des::formation_closed_loop(b.graph));
    it = made.emplace(sectors, std::move(b)).first;
  }
  return it->second;
}

Eigen::Vector2d radial(double theta) { return {std::cos(theta), std::sin(theta)}; }
Eigen::Vector2d tangential(double theta) { return {-std::sin(theta), std::cos(theta)}; }

CellLabelEntry& entry(VertexTable& t, const CellIndex& c, ControlLabel l) {
  for (CellLabelEntry& e : t.entries)
    if (e.cell == c && e.label == l) return e;
  throw std::out_of_range("no entry");
}

TEST(SwitchBlends, TheOptimisedTableBlendsEveryStartWhenEachBlendEndsBeforeTheNextSwitch) {
  const BlendCase& c = small_case();
  const SwitchBlendCheck b = check_switch_blends(c.supervisor, c.graph, c.table, 0.5, 0.5);
  EXPECT_TRUE(b.blends_complete);
  EXPECT_GT(b.switches, 0);
  EXPECT_GT(b.shared_starts, b.switches);  // a cell crossing shares an edge: two vertices at least
  EXPECT_GT(b.sampled, 0);
  EXPECT_EQ(b.starts_cut, 0) << b.first_cut;
  EXPECT_TRUE(b.continuous());
  EXPECT_GT(b.smallest_slack, 0);
}

TEST(SwitchBlends, InterruptedBlendsAreJudgedOverTheClosureAndCutAtLeastAsOften) {
  const BlendCase& c = small_case();
  const SwitchBlendCheck direct = check_switch_blends(c.supervisor, c.graph, c.table, 0.5, 0.5);
  const SwitchBlendCheck closure = check_switch_blends(c.supervisor, c.graph, c.table, 0.5, 1.0);
  EXPECT_FALSE(closure.blends_complete);
  EXPECT_EQ(closure.switches, direct.switches);
  EXPECT_EQ(closure.shared_starts, direct.shared_starts);
  EXPECT_GT(closure.judged, direct.judged);
  EXPECT_GE(closure.starts_cut, direct.starts_cut);
  EXPECT_TRUE(closure.certified()) << closure.first_sampled_violation;
}

// On 45-degree sectors the arc conditions' far-end normals bite: a turn's value at the outer vertex it
// shares with the next cell, inside its own cell's outer-arc conditions, lies outside the next cell's
// (sin 45 deg of the tangent against the far normal), so even completed blends are cut there.
TEST(SwitchBlends, WideSectorsCutTurnThenApproachStartsAtTheOuterVertex) {
  const BlendCase& c = small_case(8);
  const SwitchBlendCheck b = check_switch_blends(c.supervisor, c.graph, c.table, 0.5, 0.5);
  EXPECT_GT(b.starts_cut, 0);
  EXPECT_NE(b.first_cut.find("Ctheta+ -> "), std::string::npos) << b.first_cut;
  EXPECT_NE(b.first_cut.find("E_r+ blocked"), std::string::npos) << b.first_cut;
  EXPECT_TRUE(b.certified()) << b.first_sampled_violation;
}

// A value planted outside a blocked edge of the next cell: R(3,1) Ctheta+ shows, at its outer vertex on
// theta_2 (v3, R(3,2)'s v1), a value inside R(3,1)'s own conditions (outer arc normals at theta_1 and
// theta_2, exit across theta_2) that points out past R(3,2)'s outer-arc normal at theta_3. That start,
// blocked by R(3,2)'s Cr- (no going back to the horizon), must be cut, and named.
TEST(SwitchBlends, AStartOutsideABlockedEdgeIsCutAndNamed) {
  BlendCase c = small_case();
  const PolarPartition& p = c.table.partition;
  ASSERT_LT((p.vertex({3, 1}, 3) - p.vertex({3, 2}, 1)).norm(), 1e-9);
  const double th2 = p.theta(2);
  const Eigen::Vector2d u = 0.8 * (tangential(th2) - 0.1 * radial(th2));
  ASSERT_LT(radial(p.theta(1)).dot(u), 0);
  ASSERT_GT(radial(p.theta(3)).dot(u), 0);
  ASSERT_EQ(check_switch_blends(c.supervisor, c.graph, c.table, 0.5, 0.5).starts_cut, 0);
  entry(c.table, {3, 1}, ControlLabel::CthetaPlus).u[3] = u;
  const SwitchBlendCheck b = check_switch_blends(c.supervisor, c.graph, c.table, 0.5, 0.5);
  EXPECT_GE(b.starts_cut, 1);
  EXPECT_NE(b.first_cut.find("R(3,1) Ctheta+ -> R(3,2) "), std::string::npos) << b.first_cut;
  EXPECT_NE(b.first_cut.find("vertex v1: edge E_r+ blocked"), std::string::npos) << b.first_cut;
  EXPECT_TRUE(b.certified()) << b.first_sampled_violation;  // the cut blends are not flown; the kept ones stay inside
  EXPECT_FALSE(b.continuous());
}

// In ring 1 under C0 the supervisor expects any ring-1 crossing (keep elements): a start that would cross
// a theta edge there is in the model and is not cut; one past the outer edge is.
TEST(SwitchBlends, CrossingsTheSupervisorExpectsAreNotJudged) {
  BlendCase c = small_case();
  const PolarPartition& p = c.table.partition;
  // R(1,3)'s C0 value at its outer vertex on theta_3 (v1), shared with R(1,2)'s v3. Inside R(1,3)'s own
  // conditions it points away from R(1,2) (+theta), i.e. across R(1,2)'s theta+ edge: every keep crossing
  // R(1,3) -> R(1,2) starts so.
  const double th3 = p.theta(3);
  const Eigen::Vector2d across_theta = 0.6 * (0.8 * tangential(th3) - 0.6 * radial(th3));
  ASSERT_LT(radial(p.theta(4)).dot(across_theta), 0);
  entry(c.table, {1, 3}, ControlLabel::C0).u[1] = across_theta;
  const SwitchBlendCheck keep = check_switch_blends(c.supervisor, c.graph, c.table, 0.5, 0.5);
  EXPECT_EQ(keep.starts_cut, 0) << keep.first_cut;
  EXPECT_TRUE(keep.certified()) << keep.first_sampled_violation;
  // Outward: past R(1,2)'s outer edge (leaving ring 1 is not in the model), and past R(1,3)'s own, so the
  // blends into this value leave too, which B finds: not certified.
  entry(c.table, {1, 3}, ControlLabel::C0).u[1] = 0.6 * radial(th3);
  const SwitchBlendCheck out = check_switch_blends(c.supervisor, c.graph, c.table, 0.5, 0.5);
  EXPECT_EQ(out.starts_cut, 1);
  EXPECT_NE(out.first_cut.find("R(1,3) C0 -> R(1,2) C0, vertex v3: edge E_r+"), std::string::npos) << out.first_cut;
  EXPECT_FALSE(out.certified());
  EXPECT_NE(out.first_sampled_violation.find("-> R(1,3) C0, vertex v1: edge E_r+"), std::string::npos) << out.first_sampled_violation;
}

// The argument the flight module relies on (a blend between two values inside the open half-spaces stays
// inside), checked by B's sampling over random tables: every value at every vertex drawn at random in the
// ball among those meeting its own entry's blocked-edge conditions (what the flown tables are validated
// for), so the starts vary far beyond the optimiser's. A sampled violation would refute the argument.
TEST(SwitchBlends, PropertyKeptBlendsStayInsideOverRandomTables) {
  std::mt19937 rng(20261222);
  int kept_somewhere = 0, cut_somewhere = 0;
  for (int draw = 0; draw < 25; ++draw) {
    BlendCase c = small_case();
    testing::randomise_vertex_values(c.table, rng, false, 200);
    for (double smoothing : {0.5, 1.0}) {
      const SwitchBlendCheck b = check_switch_blends(c.supervisor, c.graph, c.table, 0.5, smoothing, 8);
      ASSERT_EQ(b.sampled_violations, 0) << "draw " << draw << ": " << b.first_sampled_violation;
      EXPECT_LE(b.starts_cut, b.shared_starts);
      kept_somewhere += b.sampled > 0;
      cut_somewhere += b.starts_cut > 0;
    }
  }
  EXPECT_EQ(kept_somewhere, 50);  // the property was exercised, not vacuous
  EXPECT_GT(cut_somewhere, 25);   // and the draws reach starts the rule must cut
}

TEST(SwitchBlends, SlerpTurnsAtAConstantRateWithLinearMagnitude) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d a(n(rng), n(rng), n(rng)), b(n(rng), n(rng), n(rng));
    const double total = std::atan2(a.cross(b).norm(), a.dot(b));
    EXPECT_LT((slerp_blend(a, b, 0) - a).norm(), 1e-12);
    EXPECT_LT((slerp_blend(a, b, 1) - b).norm(), 1e-12);
    for (double s : {0.25, 0.5, 0.9}) {
      const Eigen::Vector3d u = slerp_blend(a, b, s);
      EXPECT_NEAR(u.norm(), (1 - s) * a.norm() + s * b.norm(), 1e-12);
      EXPECT_NEAR(std::atan2(a.cross(u).norm(), a.dot(u)), s * total, 1e-9);
      EXPECT_NEAR(a.cross(b).normalized().dot(u), 0, 1e-9);  // in the plane of a and b
    }
  }
}

TEST(SwitchBlends, OppositeDirectionsTurnWithinThePlane) {
  const Eigen::Vector3d a(0.6, 0.8, 0);
  for (double s : {0.25, 0.5, 0.75}) {
    const Eigen::Vector3d u = slerp_blend(a, -0.5 * a, s);
    EXPECT_EQ(u.z(), 0);
    EXPECT_NEAR(u.norm(), 1 - 0.5 * s, 1e-12);
    EXPECT_NEAR(std::acos(a.normalized().dot(u.normalized())), s * M_PI, 1e-9);
  }
}

TEST(SwitchBlends, RefusesBadArgumentsByName) {
  const BlendCase& c = small_case();
  auto message = [&](double tau, double dt, int samples) {
    try {
      check_switch_blends(c.supervisor, c.graph, c.table, tau, dt, samples);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(0, 0.5, 4).find("tau_d_s"), std::string::npos);
  EXPECT_NE(message(0.5, -1, 4).find("smoothing_s"), std::string::npos);
  EXPECT_NE(message(0.5, NAN, 4).find("smoothing_s"), std::string::npos);
  EXPECT_NE(message(0.5, 0.5, 0).find("samples_per_blend"), std::string::npos);
  const des::CellGraph other = des::cell_graph(PolarPartition(15, 2, 8, CountConvention::Cells));
  EXPECT_THROW(check_switch_blends(c.supervisor, other, c.table, 0.5, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace hfc::formation
