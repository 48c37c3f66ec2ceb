// 3-D cell controllers: the closed-form facet maxima against dense sampling,
// and the thesis's 3-D configuration (n_r = 15, n_theta = 20, n_phi = 10).
#include <gtest/gtest.h>

#include <random>

#include "analysis/formation_validator.hpp"
#include "synthesis/formation/spherical_controllers.hpp"
#include "synthesis/formation/vertex_optimiser.hpp"

namespace hfc::formation {
namespace {

TEST(FacetMax, ClosedFormMatchesDenseSamplingOnEveryFacetKind) {
  const SphericalPartition p(50, 15, 20, 10, CountConvention::Cells);
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0, 1);
  // Three hand-picked cells with C0 and Cr-, and five random cells with C0 and a random exit label
  // (ring 1, the axis cones and every label are reached by chance; the dense sampling is the cost).
  std::vector<std::pair<SphericalCellIndex, Label3>> cases;
  for (const SphericalCellIndex c : {SphericalCellIndex{3, 4, 1}, SphericalCellIndex{3, 17, 5}, SphericalCellIndex{7, 9, 10}})
    for (Label3 l : {Label3::C0, Label3::CrMinus}) cases.emplace_back(c, l);
  std::uniform_int_distribution<int> ring(1, 15), sector(1, 20), cone(1, 10), exit(1, 6);
  for (int k = 0; k < 5; ++k) {
    const SphericalCellIndex c{ring(rng), sector(rng), cone(rng)};
    cases.emplace_back(c, Label3::C0);
    if (const Label3 l = kAllLabels3[static_cast<std::size_t>(exit(rng))]; label_allowed(p, c, l)) cases.emplace_back(c, l);
  }
  for (const auto& [c, l] : cases) {
    const CellConstraints3 cc = cell_constraints(p, c, l);
    for (int m = 0; m < 8; ++m)
      for (const FacetCondition& f : cc.at[m]) {
        const std::vector<Eigen::Vector3d> normals = facet_samples(f, 201);
        for (int k = 0; k < 10; ++k) {
          const Eigen::Vector3d u(nd(rng), nd(rng), nd(rng));
          double sampled = -1e300;
          for (const auto& n : normals) sampled = std::max(sampled, n.dot(u));
          const double exact = facet_max(f, u);
          // The trigonometry cell_constraints precomputes gives what facet_max computes itself.
          FacetCondition bare = f;
          bare.has_trig = false;
          EXPECT_NEAR(facet_max(bare, u), exact, 1e-12 * u.norm());
          // Sampling can only find less; with 201 points per axis the gap is
          // below |u| (1 - cos(half a step)) ~ 3e-7 |u|.
          EXPECT_GE(exact, sampled - 1e-12) << to_string(f.facet);
          EXPECT_LE(exact - sampled, 1e-6 * u.norm()) << to_string(f.facet);
        }
      }
  }
}

TEST(SphericalControllers, PlantRestrictions) {
  const SphericalPartition p(50, 15, 20, 10, CountConvention::Cells);
  EXPECT_FALSE(label_allowed(p, {1, 1, 5}, Label3::CrMinus));
  EXPECT_FALSE(label_allowed(p, {15, 1, 5}, Label3::CrPlus));
  EXPECT_FALSE(label_allowed(p, {4, 1, 1}, Label3::CphiMinus));
  EXPECT_FALSE(label_allowed(p, {4, 1, 10}, Label3::CphiPlus));
  // Cells on the polar axis have no cone facet there.
  for (const auto& v : cell_constraints(p, {4, 2, 1}, Label3::C0).at)
    for (const auto& f : v) EXPECT_NE(f.facet, Facet::PhiMinus);
}

// The onboard judge's per-cell form (cell_facets + vertex_margin without the
// lists) against cell_constraints' lists: equal, bit for bit, at every vertex of
// every cell and allowed label of the thesis's partition and of one with the
// other count convention, for random values inside and beyond the bound (both norms).
TEST(SphericalControllers, TheCellFacetsFormGivesTheListsMarginsExactly) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(-1.3, 1.3);
  long compared = 0;
  for (const SphericalPartition& p : {SphericalPartition(50, 15, 20, 10, CountConvention::Cells), SphericalPartition(30, 4, 6, 5, CountConvention::Curves)}) {
    for (int r = 1; r <= p.rings(); ++r)
      for (int t = 1; t <= p.sectors(); ++t)
        for (int k = 1; k <= p.cones(); ++k) {
          const SphericalCellIndex c{r, t, k};
          const CellFacets3 cf = cell_facets(p, c);
          for (Label3 l : kAllLabels3) {
            if (!label_allowed(p, c, l)) continue;
            const CellConstraints3 cs = cell_constraints(p, c, l);
            for (int m = 0; m < 8; ++m)
              for (VelocityBound::Kind kind : {VelocityBound::Kind::Ball, VelocityBound::Kind::Box}) {
                const Eigen::Vector3d u(x(rng), x(rng), x(rng));
                const double lists = vertex_margin(cs.at[static_cast<std::size_t>(m)], u, kind, 1.0);
                const double facets = vertex_margin(cf, l, m, u, kind, 1.0);
                ASSERT_EQ(lists, facets) << "cell " << r << "," << t << "," << k << " label " << to_string(l) << " vertex " << m;
                ++compared;
              }
          }
        }
  }
  EXPECT_GT(compared, 300000);
}

TEST(SphericalControllers, ThesisConfigurationIsFeasibleWithExactMargins) {
  const SphericalPartition p(50, 15, 20, 10, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  const VertexTable3 t = optimise_vertex_table_3d(p, U, {});
  VertexOptions nl;
  nl.solver = Solver::NLopt;
  const VertexTable3 t2 = optimise_vertex_table_3d(p, U, nl);
  ASSERT_EQ(t.entries.size(), t2.entries.size());
  int used = 0;
  for (std::size_t q = 0; q < t.entries.size(); ++q) {
    const CellLabelEntry3& e = t.entries[q];
    // The labels the supervisors of Section 4.6.3 command.
    const bool supervisor = (e.label == Label3::C0 && e.cell.ring == 1) || e.label == Label3::CrMinus ||
                            e.label == Label3::CthetaPlus;
    if (supervisor) {
      ++used;
      EXPECT_TRUE(e.feasible) << e.reason;
    }
    if (e.feasible && t2.entries[q].feasible) {
      for (int m = 0; m < 8; ++m) EXPECT_NEAR(e.vertex_margin[m], t2.entries[q].vertex_margin[m], 1e-5) << e.reason;
    }
  }
  EXPECT_EQ(used, 20 * 10 * (1 + 14 + 15));

  // The simulation check in every cell (every sector, ring and cone) for the
  // supervisor's labels: 27 sampled start points each.
  SimulationOptions so;
  so.samples_per_axis = 3;
  so.dt_s = 0.1;
  int simulated = 0;
  for (const CellLabelEntry3& e : t.entries) {
    if (!((e.label == Label3::C0 && e.cell.ring == 1) || e.label == Label3::CrMinus || e.label == Label3::CthetaPlus))
      continue;
    const SimulationCheck3 s = simulate_entry_3d(p, U, e, so);
    EXPECT_TRUE(s.ok()) << s.first_failure;
    ++simulated;
  }
  EXPECT_EQ(simulated, 20 * 10 * (1 + 14 + 15));
}

// The symmetric entries (mirrored cones, C_theta^- from C_theta^+, rotated
// sectors) are images of a few optimised ones; every entry's exact margin is
// computed on its own cell, so a wrong image would show as a different margin
// from its mirror partner's (the exact problem is mirror symmetric).
TEST(SphericalControllers, MirrorImagesHaveTheirPartnersExactMargins) {
  const SphericalPartition p(30, 4, 6, 6, CountConvention::Cells);
  const VertexTable3 t = optimise_vertex_table_3d(p, {VelocityBound::Kind::Ball, 1.0}, {});
  auto find = [&](const SphericalCellIndex& c, Label3 l) -> const CellLabelEntry3& {
    for (const auto& e : t.entries)
      if (e.cell == c && e.label == l) return e;
    throw std::runtime_error("missing entry");
  };
  auto mirror_phi = [](Label3 l) { return l == Label3::CphiPlus ? Label3::CphiMinus : l == Label3::CphiMinus ? Label3::CphiPlus : l; };
  int pairs = 0;
  for (const auto& e : t.entries) {
    ASSERT_TRUE(e.feasible) << e.reason;
    const CellLabelEntry3& m = find({e.cell.ring, e.cell.sector, p.cones() + 1 - e.cell.cone}, mirror_phi(e.label));
    EXPECT_NEAR(e.margin, m.margin, 1e-9) << to_string(e.label) << " in R(" << e.cell.ring << "," << e.cell.sector << "," << e.cell.cone << ")";
    if (e.label == Label3::CthetaMinus) { EXPECT_NEAR(e.margin, find(e.cell, Label3::CthetaPlus).margin, 1e-9); }
    const CellLabelEntry3& r = find({e.cell.ring, 1, e.cell.cone}, e.label);
    EXPECT_NEAR(e.margin, r.margin, 1e-9);
    ++pairs;
  }
  EXPECT_GT(pairs, 100);
}

// Constraint generation solves the whole problem, not a relaxation: with 300
// sampled normals in a cone, the result's margin over all of them is at least
// that of every point of a 61^3 grid over the ball, and within the grid's
// resolution of the best one.
TEST(VertexOptimiser, ConstraintGenerationReachesTheFullProblemsOptimum) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0, 1);
  LinearVertexTask task;
  task.progress = Eigen::Vector3d(1, 0, 0);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d c = (Eigen::Vector3d(-1.0, 0.0, 0.0) + 0.25 * Eigen::Vector3d(g(rng), g(rng), g(rng))).normalized();
    task.c.push_back(c);
  }
  auto margin = [&](const Eigen::Vector3d& u) {
    double m = INFINITY;
    for (const auto& c : task.c) m = std::min(m, -c.dot(u));
    return m;
  };
  double grid_best = -INFINITY;
  const int n = 61;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        const Eigen::Vector3d u(-1 + 2.0 * a / (n - 1), -1 + 2.0 * b / (n - 1), -1 + 2.0 * c / (n - 1));
        if (u.norm() <= 1) grid_best = std::max(grid_best, margin(u));
      }
  for (Solver s : {Solver::Ipopt, Solver::NLopt}) {
    VertexOptions o;
    o.solver = s;
    const LinearVertexResult r = solve_linear_vertex_tasks({task}, VelocityBound::Kind::Ball, 1.0, 3, o).front();
    ASSERT_EQ(r.u.size(), 3);
    ASSERT_GT(grid_best, 0.3);  // a strictly feasible cone of normals (within ~40 degrees of -x)
    EXPECT_GE(r.best_margin, grid_best - 1e-9) << to_string(s);
    EXPECT_LE(r.best_margin, grid_best + 2.0 * std::sqrt(3.0) / (n - 1)) << to_string(s);  // a grid point lies within half a diagonal
    EXPECT_GE(r.margin, 0.9 * r.best_margin * (1 - 1e-6)) << to_string(s);  // stage 2 keeps (1 - slack) of it
    EXPECT_NEAR(r.margin, margin(Eigen::Vector3d(r.u)), 1e-12);
  }
}

// Joint optimisation in 3-D: physical vertices found by position, degenerate
// ones included once; and what it finds. Every vertex off the polar axis lies
// on a theta-plane and on a cone; one value there needs the two cells beside it
// in theta to cross the plane the same way (both C_theta^+ or both C_theta^-)
// and the two beside it in phi to cross the cone the same way (both C_phi^+ or
// both C_phi^-), and the four cells around the vertex cannot all carry both.
// So with one label per cell no off-axis vertex admits a continuous choice,
// whatever the pattern, and under the supervisor's pattern none at all.
TEST(JointOptimisation3D, VerticesAreFoundOnceAndNoneAdmitsOneValueWithOneLabelPerCell) {
  const SphericalPartition p(30, 3, 4, 4, CountConvention::Cells);
  const VelocityBound U{VelocityBound::Kind::Ball, 1.0};
  const int R = p.rings(), S = p.sectors(), K = p.cones();
  const auto pattern = [](const SphericalCellIndex& c) { return c.ring == 1 ? Label3::C0 : Label3::CrMinus; };
  for (Solver s : {Solver::Ipopt, Solver::NLopt}) {
    VertexOptions o;
    o.solver = s;
    const JointTable3 t = optimise_jointly_3d(p, U, o, pattern);
    // The centre, two axis points per ring curve, and S (K - 1) off-axis points per ring curve.
    ASSERT_EQ(t.vertices.size(), static_cast<std::size_t>(1 + R * (2 + S * (K - 1))));
    for (const SharedVertex3& v : t.vertices) {
      const double r = v.position.norm(), rho = v.position.head<2>().norm();
      std::size_t expected;
      const bool horizon = std::abs(r - 30) < 1e-9;
      if (r < 1e-9) expected = 4u * S * K;                     // every ring-1 cell, its four vertices at r = 0
      else if (rho < 1e-9) expected = (horizon ? 2u : 4u) * S;  // every sector's top (bottom) cone, m_theta = 0, 1
      else expected = horizon ? 4u : 8u;
      EXPECT_EQ(v.incident.size(), expected) << v.position.transpose();
      EXPECT_FALSE(v.feasible) << v.position.transpose();
      EXPECT_LE(v.margin, 1e-7);
    }
    EXPECT_EQ(t.infeasible, static_cast<int>(t.vertices.size()));
  }
  // Any pattern: here a pseudo-random one over the labels each cell allows.
  std::mt19937 rng(3);
  const auto any = [&](const SphericalCellIndex& c) {
    std::vector<Label3> allowed;
    for (Label3 l : kAllLabels3)
      if (label_allowed(p, c, l)) allowed.push_back(l);
    return allowed[std::uniform_int_distribution<std::size_t>(0, allowed.size() - 1)(rng)];
  };
  const JointTable3 t = optimise_jointly_3d(p, U, {}, any);
  for (const SharedVertex3& v : t.vertices)
    if (v.position.head<2>().norm() > 1e-9) { EXPECT_FALSE(v.feasible) << v.position.transpose(); }
}

}  // namespace
}  // namespace hfc::formation
