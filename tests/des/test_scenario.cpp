// Section 4.5's collision-avoidance scenario, end to end: the closed-loop
// automaton G || S_F || S_C is driven by the detection events that a
// simulation of the optimised cell controllers produces. Follower starts in
// R_{4,1}, leader sits in R_{3,1}: the thesis says the follower "first turned
// to the region R_{4,2} and then resumed reaching the formation".
#include <gtest/gtest.h>

#include <cmath>

#include "synthesis/des/formation_supervisors.hpp"
#include "synthesis/formation/vertex_optimiser.hpp"

namespace hfc::des {
namespace {

using namespace formation;

TEST(Section45Scenario, TurnsToTheNeighbouringSectorThenReachesRingOne) {
  const PolarPartition p(20, 5, 13, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  VertexOptions o;
  o.solver = Solver::NLopt;
  const VertexTable table = optimise_vertex_table(p, U, o);
  const Automaton cl = formation_closed_loop(p);
  const CellIndex leader{3, 1};

  const double th0 = 0.5 * p.sector_width();
  Eigen::Vector2d x(14 * std::cos(th0), 14 * std::sin(th0));  // inside R_{4,1}
  CellIndex cell = p.cell_of(x);
  ASSERT_EQ(cell, (CellIndex{4, 1}));
  int s = -1;
  for (int q = 0; q < cl.states(); ++q)
    if (cl.initial(q) && cl.state_name(q).rfind(region_name(cell) + "|", 0) == 0) s = q;
  ASSERT_GE(s, 0);

  std::vector<CellIndex> visited{cell};
  bool alarmed_here = false;
  double t = 0;
  for (int step = 0; step < 20 && cell.ring > 1; ++step) {
    // The detector: the leader lies on the follower's path (same sector, inner ring).
    if (!alarmed_here && cell.sector == leader.sector && leader.ring < cell.ring) {
      const auto next = cl.next(s, *cl.event("C"));
      ASSERT_TRUE(next.has_value()) << "the alarm must be possible in " << cl.state_name(s);
      s = *next;
      alarmed_here = true;
    }
    // The supervisor's command: exactly one controllable event is enabled.
    std::vector<std::string> commands;
    for (const auto& [e, y] : cl.out(s))
      if (cl.event_info(e).controllable) commands.push_back(cl.event_info(e).name);
    ASSERT_EQ(commands.size(), 1u) << cl.state_name(s);
    const ControlLabel label = *parse_label(commands[0]);
    s = *cl.next(s, *cl.event(commands[0]));
    // The actuator: the cell's multi-affine field until the trajectory leaves the cell.
    const CellLabelEntry& e = table.at(cell, label);
    CellIndex now = cell;
    for (int k = 0; k < 100000 && now == cell; ++k) {
      const auto f = [&](const Eigen::Vector2d& y) { return interpolate(p, cell, e.u, y); };
      const double h = 0.02;
      const Eigen::Vector2d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      t += h;
      now = p.cell_of(x);
    }
    ASSERT_NE(now, cell) << "did not leave " << region_name(cell) << " under " << commands[0];
    // The detection event must be the one the closed loop expects.
    const auto d = cl.event(detection_name(cell, now));
    ASSERT_TRUE(d.has_value()) << detection_name(cell, now);
    const auto next = cl.next(s, *d);
    ASSERT_TRUE(next.has_value()) << "unexpected detection " << detection_name(cell, now) << " in " << cl.state_name(s);
    s = *next;
    cell = now;
    visited.push_back(cell);
    alarmed_here = false;
  }
  const std::vector<CellIndex> expected{{4, 1}, {4, 2}, {3, 2}, {2, 2}, {1, 2}};
  EXPECT_EQ(visited, expected);
  EXPECT_LT(t, 60.0);
  // In ring 1 the supervisor keeps the formation with C0, and the field keeps the follower there.
  ASSERT_TRUE(cl.next(s, *cl.event("C0")).has_value());
  const CellLabelEntry& keep = table.at(cell, ControlLabel::C0);
  for (int k = 0; k < 5000; ++k) {
    x += 0.02 * interpolate(p, cell, keep.u, x);
    ASSERT_EQ(p.cell_of(x), cell) << "left ring 1 at step " << k;
  }
}

}  // namespace
}  // namespace hfc::des

namespace hfc::des {
namespace {

using namespace formation;

Eigen::Vector3d field(const SphericalPartition& p, const CellLabelEntry3& e, const Eigen::Vector3d& x) {
  return interpolate(p, e.cell, e.u, x);
}

TEST(Section464Scenario, TurnsToTheNextSectorThenReachesTheInnerSphere) {
  // Follower at (dx, dy, dz) = (-17, -18, -8) (R_{8,13,5}), leader in R_{7,13,5}:
  // "the follower first has moved towards the region R_{8,14,5} to avoid the
  // collision, and then it has resumed reaching the formation".
  const SphericalPartition p(50, 15, 20, 10, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  VertexOptions o;
  o.solver = Solver::NLopt;
  const VertexTable3 table = optimise_vertex_table_3d(p, U, o);
  auto entry = [&](const SphericalCellIndex& c, Label3 l) -> const CellLabelEntry3& {
    for (const auto& e : table.entries)
      if (e.cell == c && e.label == l) return e;
    throw std::out_of_range("no entry");
  };
  const Automaton cl = formation_closed_loop(p);
  const SphericalCellIndex leader{7, 13, 5};
  Eigen::Vector3d x(-17, -18, -8);
  SphericalCellIndex cell = p.cell_of(x);
  ASSERT_EQ(cell, (SphericalCellIndex{8, 13, 5}));
  int s = *cl.state(region_name(cell) + "|S_F:" + region_name(cell) + "|S_C:" + region_name(cell));
  std::vector<SphericalCellIndex> visited{cell};
  for (int step = 0; step < 40 && cell.ring > 1; ++step) {
    if (cell.sector == leader.sector && cell.cone == leader.cone && leader.ring < cell.ring) s = *cl.next(s, *cl.event("C"));
    std::string command;
    for (const auto& [e, y] : cl.out(s))
      if (cl.event_info(e).controllable) command = cl.event_info(e).name;
    ASSERT_FALSE(command.empty()) << cl.state_name(s);
    Label3 label = Label3::C0;
    for (Label3 l : kAllLabels3)
      if (to_string(l) == command) label = l;
    s = *cl.next(s, *cl.event(command));
    const CellLabelEntry3& e = entry(cell, label);
    SphericalCellIndex now = cell;
    for (int k = 0; k < 200000 && now == cell; ++k) {
      const double h = 0.02;
      const Eigen::Vector3d k1 = field(p, e, x), k2 = field(p, e, x + 0.5 * h * k1), k3 = field(p, e, x + 0.5 * h * k2),
                            k4 = field(p, e, x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      now = p.cell_of(x);
    }
    ASSERT_NE(now, cell) << "did not leave " << region_name(cell);
    const auto d = cl.event(detection_name(region_name(cell), region_name(now)));
    ASSERT_TRUE(d.has_value()) << "not a facet crossing: " << region_name(cell) << " -> " << region_name(now);
    const auto next = cl.next(s, *d);
    ASSERT_TRUE(next.has_value()) << "unexpected " << cl.event_info(*d).name << " in " << cl.state_name(s);
    s = *next;
    cell = now;
    visited.push_back(cell);
  }
  ASSERT_GE(visited.size(), 3u);
  EXPECT_EQ(visited[1], (SphericalCellIndex{8, 14, 5}));  // the turn
  for (std::size_t k = 2; k < visited.size(); ++k) EXPECT_EQ(visited[k].ring, visited[k - 1].ring - 1);  // then inwards
  EXPECT_EQ(visited.back().ring, 1);
}

}  // namespace
}  // namespace hfc::des
