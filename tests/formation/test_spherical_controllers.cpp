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
  for (const SphericalCellIndex c : {SphericalCellIndex{3, 4, 1}, SphericalCellIndex{3, 17, 5}, SphericalCellIndex{7, 9, 10}})
    for (Label3 l : {Label3::C0, Label3::CrMinus}) {
      const CellConstraints3 cc = cell_constraints(p, c, l);
      for (int m = 0; m < 8; ++m)
        for (const FacetCondition& f : cc.at[m]) {
          const std::vector<Eigen::Vector3d> normals = facet_samples(f, 201);
          for (int k = 0; k < 20; ++k) {
            const Eigen::Vector3d u(nd(rng), nd(rng), nd(rng));
            double sampled = -1e300;
            for (const auto& n : normals) sampled = std::max(sampled, n.dot(u));
            const double exact = facet_max(f, u);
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

  // The simulation check on sector 1 (the other sectors are its rotations about
  // the vertical, exactly, for the ball bound), every ring and cone, for the
  // supervisor's labels.
  SimulationOptions so;
  so.samples_per_axis = 3;
  so.dt_s = 0.1;
  int simulated = 0;
  for (const CellLabelEntry3& e : t.entries) {
    if (e.cell.sector != 1) continue;
    if (!((e.label == Label3::C0 && e.cell.ring == 1) || e.label == Label3::CrMinus || e.label == Label3::CthetaPlus))
      continue;
    const SimulationCheck3 s = simulate_entry_3d(p, U, e, so);
    EXPECT_TRUE(s.ok()) << s.first_failure;
    ++simulated;
  }
  EXPECT_EQ(simulated, 10 * (1 + 14 + 15));
}

}  // namespace
}  // namespace hfc::formation
