// Cell controllers: the admissible sets U_m, the vertex optimisation (Ipopt and
// NLopt, cross-checked and checked against a brute-force direction scan), the
// validator on optimised and on the thesis's closed-form tables, and the
// simulation check of the abstraction.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/formation_validator.hpp"
#include "formation/thesis_closed_forms.hpp"
#include "synthesis/formation/vertex_optimiser.hpp"

namespace hfc::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector2d polar_vec(double mag, double ang) { return mag * Eigen::Vector2d(std::cos(ang), std::sin(ang)); }

TEST(CellConstraints, ArcEndpointsImplyTheWholeArc) {
  // Any u meeting the two end inequalities of an arc meets them at every point
  // of the arc (the exactness argument of cell_controllers.hpp).
  const PolarPartition p(20, 5, 13, CountConvention::Cells);
  const CellIndex c{3, 4};
  const CellConstraints cc = cell_constraints(p, c, ControlLabel::C0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(0, 2 * kPi);
  int tested = 0;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector2d u = polar_vec(1.0, ang(rng));
    // v1 lies on E_r+ (outer arc) and E_theta-.
    bool ok = true;
    for (const auto& q : cc.at[1]) ok = ok && q.c.dot(u) < 0;
    if (!ok) continue;
    ++tested;
    for (int s = 0; s <= 200; ++s) {
      const double th = p.theta(c.sector) + p.sector_width() * s / 200.0;
      EXPECT_LT(Eigen::Vector2d(std::cos(th), std::sin(th)).dot(u), 0.0);
    }
  }
  EXPECT_GT(tested, 100);
}

TEST(CellConstraints, PlantRestrictionsAndWideSectors) {
  const PolarPartition p(20, 5, 13, CountConvention::Cells);
  EXPECT_FALSE(label_allowed(p, {1, 3}, ControlLabel::CrMinus));
  EXPECT_FALSE(label_allowed(p, {5, 3}, ControlLabel::CrPlus));
  EXPECT_TRUE(label_allowed(p, {5, 3}, ControlLabel::CrMinus));
  EXPECT_FALSE(parse_label("Cq+").has_value());
  EXPECT_EQ(parse_label("Ctheta+"), ControlLabel::CthetaPlus);
  // Two sectors of width pi: no vertex value crosses a half-circle arc strictly.
  const PolarPartition wide(20, 3, 2, CountConvention::Cells);
  EXPECT_FALSE(cell_constraints(wide, {2, 1}, ControlLabel::C0).infeasible_reason.empty());
}

double brute_force_best_margin(const std::vector<VertexConstraint>& cs, const VelocityBound& U) {
  // The margin is homogeneous in u, so its maximum lies on the boundary of U (or
  // at u = 0, margin 0, when nothing is feasible). Scan the boundary by angle,
  // then zoom in around the best angle twice: the maximum of a minimum of
  // cosines is a kink, so a plain grid would be off by about its step.
  auto at = [&](double a) {
    Eigen::Vector2d d(std::cos(a), std::sin(a));
    if (U.kind == VelocityBound::Kind::Box) d /= d.cwiseAbs().maxCoeff();
    return vertex_margin(cs, U.v_max * d, U);
  };
  double best_a = 0, best = at(0), step = 2 * kPi / 20000;
  for (int k = 1; k < 20000; ++k)
    if (at(k * step) > best) best = at(best_a = k * step);
  for (int zoom = 0; zoom < 3; ++zoom) {
    const double centre = best_a;
    for (int k = -2000; k <= 2000; ++k)
      if (at(centre + k * step / 1000) > best) best = at(best_a = centre + k * step / 1000);
    step /= 1000;
  }
  return std::max(best, 0.0);
}

TEST(VertexOptimiser, IpoptAndNloptAgreeWithABruteForceScan) {
  const PolarPartition p(20, 5, 13, CountConvention::Cells);
  for (auto kind : {VelocityBound::Kind::Ball, VelocityBound::Kind::Box}) {
    const VelocityBound U{kind, 1.0};
    for (const CellIndex c : {CellIndex{1, 1}, CellIndex{3, 7}, CellIndex{5, 13}})
      for (ControlLabel l : kAllLabels) {
        if (!label_allowed(p, c, l)) continue;
        const CellConstraints cc = cell_constraints(p, c, l);
        for (int m = 0; m < 4; ++m) {
          VertexOptions o;
          o.solver = Solver::Ipopt;
          const VertexSolution a = optimise_vertex(cc.at[m], U, progress_direction(p, c, l), l == ControlLabel::C0, o);
          o.solver = Solver::NLopt;
          const VertexSolution b = optimise_vertex(cc.at[m], U, progress_direction(p, c, l), l == ControlLabel::C0, o);
          const double ref = brute_force_best_margin(cc.at[m], U);
          // The zoomed scan resolves the optimum to ~1e-12; the solvers stop at 1e-10.
          EXPECT_NEAR(a.best_margin, ref, 1e-7) << to_string(l) << " v" << m;
          EXPECT_NEAR(b.best_margin, ref, 1e-7) << to_string(l) << " v" << m;
          if (a.feasible) {
            EXPECT_GE(a.margin, 0.9 * a.best_margin * (1 - 1e-6));
            EXPECT_GE(b.margin, 0.9 * b.best_margin * (1 - 1e-6));
            EXPECT_TRUE(U.contains(a.u) && U.contains(b.u));
          }
        }
      }
  }
}

// The labels the supervisors of Section 4.4.2 command: C0 in ring 1, C_r^- in
// rings >= 2 (reaching), C_theta^+ everywhere (collision avoidance).
bool used_by_supervisor(const CellLabelEntry& e) {
  return (e.label == ControlLabel::C0 && e.cell.ring == 1) || (e.label == ControlLabel::CrMinus) ||
         e.label == ControlLabel::CthetaPlus;
}

struct Config {
  double R_m;
  int n_r, n_theta;
};

class ThesisConfigurations : public ::testing::TestWithParam<Config> {};

TEST_P(ThesisConfigurations, EverySupervisorLabelIsFeasibleValidatedAndSimulates) {
  const Config cfg = GetParam();
  const PolarPartition p(cfg.R_m, cfg.n_r, cfg.n_theta, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  const VertexTable t = optimise_vertex_table(p, U, {});  // Ipopt, all vertices stacked
  VertexOptions with_nlopt;
  with_nlopt.solver = Solver::NLopt;
  const VertexTable t2 = optimise_vertex_table(p, U, with_nlopt);  // NLopt, one vertex at a time
  ASSERT_EQ(t.entries.size(), t2.entries.size());
  for (std::size_t k = 0; k < t.entries.size(); ++k)
    for (int m = 0; m < 4 && t.entries[k].feasible; ++m)
      EXPECT_NEAR(t.entries[k].vertex_margin[m], t2.entries[k].vertex_margin[m], 1e-6) << t.entries[k].reason;
  int used = 0;
  for (const CellLabelEntry& e : t.entries) {
    const LabelVerdict v = validate_entry(p, U, e);
    EXPECT_EQ(v.holds, e.feasible) << v.reason;
    if (!used_by_supervisor(e)) continue;
    ++used;
    EXPECT_TRUE(e.feasible) << e.reason;
    EXPECT_TRUE(v.holds) << v.reason;
    EXPECT_GT(v.margin, 0.0);
    SimulationOptions so;
    so.samples_per_axis = 4;
    so.dt_s = 0.1;
    const SimulationCheck s = simulate_entry(p, U, e, so);
    EXPECT_TRUE(s.ok()) << s.first_failure;
  }
  EXPECT_EQ(used, p.sectors() * (1 + (p.rings() - 1) + p.rings()));
}

INSTANTIATE_TEST_SUITE_P(Thesis, ThesisConfigurations, ::testing::Values(Config{20, 5, 13}, Config{50, 10, 20}));

CellLabelEntry thesis_c0(const PolarPartition& p, const CellIndex& c) { return thesis::section_4_5_c0(p, c); }

TEST(ThesisClosedForms, C0OfSection45HoldsAndTheOptimiserDoesAtLeastAsWell) {
  const PolarPartition p(20, 5, 13, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  const VertexTable t = optimise_vertex_table(p, U, {});
  for (int i = 1; i <= p.rings(); ++i)
    for (int j = 1; j <= p.sectors(); ++j) {
      const LabelVerdict theirs = validate_entry(p, U, thesis_c0(p, {i, j}));
      if (i == 1) {
        // Measured: in ring 1 the two centre vertices v0 = v2 get different
        // values, and v0's points out across the other radial edge: the field
        // is two-valued at the centre (Remark 3), so Corollary 2 fails there.
        EXPECT_FALSE(theirs.holds);
        EXPECT_NE(theirs.reason.find("R_{1," + std::to_string(j) + "} C0: at v0"), std::string::npos) << theirs.reason;
        continue;
      }
      // Measured: elsewhere the thesis's circulating C0 field satisfies Corollary 2,
      // with a margin of sin(0.1 dtheta) = 0.048 set by its outer-arc vertices.
      EXPECT_TRUE(theirs.holds) << theirs.reason;
      EXPECT_NEAR(theirs.margin, std::sin(0.1 * p.sector_width()), 1e-9);
      const LabelVerdict ours = validate_entry(p, U, t.at({i, j}, ControlLabel::C0));
      EXPECT_GE(ours.margin, theirs.margin) << "R_{" << i << "," << j << "}";
      EXPECT_DOUBLE_EQ(ours.margin, t.at({i, j}, ControlLabel::C0).margin);
    }
}

class Section5212 : public ::testing::TestWithParam<Config> {};

// Section 5.2.1.2's closed forms for all five labels: measured, they hold in
// every cell outside ring 1 of both thesis partitions and pass the simulation
// check; in ring 1 they give the centre two values (v0 != v2), which the
// validator rejects. The
// optimiser without a secondary objective is at least as robust everywhere
// (with the default 10 % slack it trades up to 10 % of its margin for progress,
// and may then fall below a closed form that is near the optimum).
TEST_P(Section5212, ClosedFormsHoldAndTheOptimiserIsAtLeastAsRobust) {
  const Config cfg = GetParam();
  const PolarPartition p(cfg.R_m, cfg.n_r, cfg.n_theta, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  VertexOptions pure;
  pure.secondary_slack = 0;
  const VertexTable t = optimise_vertex_table(p, U, pure);
  for (const CellLabelEntry& ours : t.entries) {
    const CellLabelEntry theirs = thesis::section_5_2_1_2(p, ours.cell, ours.label);
    const LabelVerdict v = validate_entry(p, U, theirs);
    if (ours.cell.ring == 1) {
      EXPECT_FALSE(v.holds);
      continue;
    }
    ASSERT_TRUE(v.holds) << v.reason;
    EXPECT_GE(ours.margin, v.margin - 1e-7) << "R_{" << ours.cell.ring << "," << ours.cell.sector << "} "
                                            << to_string(ours.label);
    if (ours.cell.sector == 1) {  // the rest are rotations of these
      SimulationOptions so;
      so.samples_per_axis = 4;
      so.dt_s = 0.1;
      EXPECT_TRUE(simulate_entry(p, U, theirs, so).ok());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Thesis, Section5212, ::testing::Values(Config{20, 5, 13}, Config{50, 10, 20}));

TEST(ThesisClosedForms, ValidatorNamesTheBrokenCondition) {
  const PolarPartition p(20, 5, 13, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  CellLabelEntry e = thesis_c0(p, {3, 2});
  e.u[1] = -e.u[1];  // now points out of the cell at v1
  const LabelVerdict v = validate_entry(p, U, e);
  EXPECT_FALSE(v.holds);
  EXPECT_NE(v.reason.find("R_{3,2} C0: at v1 u points out of"), std::string::npos) << v.reason;
  e = thesis_c0(p, {3, 2});
  e.u[0] *= 2;  // 2 m/s > v_max
  EXPECT_NE(validate_entry(p, U, e).reason.find("violates the velocity bound"), std::string::npos);
  // And the simulation check sees the broken field leave the invariant region.
  CellLabelEntry out = thesis_c0(p, {3, 2});
  for (auto& u : out.u) u = polar_vec(1, p.theta(2) + 0.5 * p.sector_width());  // straight outwards
  EXPECT_FALSE(simulate_entry(p, U, out).ok());
}

TEST(VertexTable, BadInput) {
  const PolarPartition p(20, 5, 13, CountConvention::Cells);
  EXPECT_THROW(optimise_vertex_table(p, {VelocityBound::Kind::Ball, 0.0}, {}), std::invalid_argument);
  const VertexTable t = optimise_vertex_table(p, {VelocityBound::Kind::Ball, 1.0}, {});
  try {
    t.at({1, 4}, ControlLabel::CrMinus);  // the plant forbids C_r^- in ring 1
    FAIL();
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("R_{1,4} label Cr-"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hfc::formation

namespace hfc::formation {
namespace {

TEST(JointOptimisation, ContinuityUnderTheSupervisorsPatternIsInfeasibleAcrossRadialEdges) {
  // The usual pattern: C0 in ring 1, C_r^- outside. Two neighbours in a ring
  // both forbid crossing the ray between them, one from each side: a shared
  // value would have to be tangent to the ray, which the strict conditions rule
  // out. So no vertex on a ray between two commanded cells admits one value:
  // this is why the thesis blends vertex values over Delta t (Theorem 9).
  const PolarPartition p(20, 5, 13, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  const auto pattern = [](const CellIndex& c) { return c.ring == 1 ? ControlLabel::C0 : ControlLabel::CrMinus; };
  for (Solver s : {Solver::Ipopt, Solver::NLopt}) {
    VertexOptions o;
    o.solver = s;
    const JointTable t = optimise_jointly(p, U, o, pattern);
    ASSERT_EQ(t.vertices.size(), 1u + 5 * 13);
    for (const SharedVertex& v : t.vertices) {
      EXPECT_FALSE(v.feasible) << "vertex (" << v.ring_curve << ", " << v.ray << ")";
      EXPECT_LE(v.margin, 1e-7);
    }
    EXPECT_EQ(t.infeasible, 1 + 5 * 13);
  }
}

TEST(JointOptimisation, WhereNeighboursAgreeTheyShareOneValue) {
  // C_theta^+ in every cell: across a ray the two neighbours agree (one exits
  // through it counter-clockwise, the other must not leave backwards), but
  // across an arc both rings forbid crossing. So exactly the horizon vertices,
  // shared only by two cells of the outer ring, admit one value, and that value
  // satisfies every incident cell's conditions.
  const PolarPartition p(20, 3, 6, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  const JointTable t = optimise_jointly(p, U, {}, [](const CellIndex&) { return ControlLabel::CthetaPlus; });
  int feasible = 0;
  for (const SharedVertex& v : t.vertices) {
    EXPECT_EQ(v.feasible, v.ring_curve == p.rings() + 1) << "vertex (" << v.ring_curve << ", " << v.ray << ")";
    if (!v.feasible) continue;
    ++feasible;
    for (const auto& [cell, m] : v.incident)
      EXPECT_GT(vertex_margin(cell_constraints(p, cell, ControlLabel::CthetaPlus).at[m], v.u, U), 0.0);
  }
  EXPECT_EQ(feasible, p.sectors());
}

}  // namespace
}  // namespace hfc::formation
