// gamma iteration and the H-infinity state-feedback gain (2.15)-(2.17).
#include <gtest/gtest.h>

#include "analysis/hinf_norm.hpp"
#include "helion_fixture.hpp"
#include "synthesis/hinf_state_feedback.hpp"

namespace hfc {
namespace {

HinfProblem scalar_problem(double a) {
  HinfProblem p;
  p.A = Eigen::MatrixXd::Constant(1, 1, a);
  p.B = Eigen::MatrixXd::Ones(1, 1);
  p.E = Eigen::MatrixXd::Ones(1, 1);
  p.C = Eigen::MatrixXd(2, 1);
  p.C << 1, 0;
  p.D = Eigen::MatrixXd(2, 1);
  p.D << 0, 1;
  return p;
}

// Closed forms for x' = a x + u + w, h = (x, u): with s = 1 - 1/g^2 the
// Hamiltonian eigenvalues are +-sqrt(a^2 + s); gamma* = 1/sqrt(1 + a^2) for
// a < 0 (the eigenvalues reach the axis) and 1 for a >= 0 (P blows up at s = 0).
TEST(HinfStateFeedback, ScalarClosedForms) {
  GammaSearchOptions o;
  o.relative_tolerance = 1e-9;
  EXPECT_NEAR(design_hinf_state_feedback(scalar_problem(-1.0), o).gamma_star, 1 / std::sqrt(2.0), 1e-8);
  EXPECT_NEAR(design_hinf_state_feedback(scalar_problem(1.0), o).gamma_star, 1.0, 1e-8);
}

TEST(HinfStateFeedback, RelativeMarginScalesWithGammaStarAndTheLargerMarginWins) {
  GammaSearchOptions o;
  o.relative_tolerance = 1e-9;
  o.margin = 0;
  o.relative_margin = 0.05;
  const HinfDesign d = design_hinf_state_feedback(scalar_problem(-1.0), o);
  EXPECT_DOUBLE_EQ(d.gamma, d.gamma_star * 1.05);
  o.margin = 0.2;  // larger than 5 % of 0.707
  EXPECT_DOUBLE_EQ(design_hinf_state_feedback(scalar_problem(-1.0), o).gamma, d.gamma_star + 0.2);
  o.margin = 0;
  o.relative_margin = 0;
  EXPECT_THROW(design_hinf_state_feedback(scalar_problem(-1.0), o), DesignError);
}

TEST(HinfStateFeedback, HelionSubsystem1ReproducesThePublishedDesign) {
  const HinfProblem p = testing::helion_problem("subsystem_1");
  const HinfDesign d = design_hinf_state_feedback(p, testing::helion_subsystem_spec("subsystem_1").gamma_search);
  // Acceptance: gamma1* within 1 % of 1.4516, F1 to its printed precision (half a unit of 1e-4).
  EXPECT_NEAR(d.gamma_star, 1.4516, 0.01 * 1.4516);
  EXPECT_NEAR(d.gamma_star, 1.4516, 0.5e-4) << "the calibrated weights reproduce every printed digit";
  EXPECT_DOUBLE_EQ(d.gamma, d.gamma_star + 0.01);
  const Eigen::MatrixXd F_pub = testing::published("subsystem_1", "F");
  EXPECT_LE((d.F - F_pub).cwiseAbs().maxCoeff(), 0.5e-4) << d.F;
  EXPECT_LE(d.relative_residual, 1e-10);
  EXPECT_GE(d.min_eigenvalue_P, 0.0);
  EXPECT_LT(d.spectral_abscissa, 0.0);
}

TEST(HinfStateFeedback, BracketIsHonest) {
  for (const char* key : {"subsystem_1", "subsystem_2"}) {
    const HinfProblem p = testing::helion_problem(key);
    GammaSearchOptions o = testing::helion_subsystem_spec(key).gamma_search;
    const HinfDesign d = design_hinf_state_feedback(p, o);
    EXPECT_FALSE(solve_hinf_are(p, d.gamma_low).solved) << key;
    EXPECT_TRUE(solve_hinf_are(p, d.gamma_high).solved) << key;
    EXPECT_LE(d.gamma_high - d.gamma_low, o.relative_tolerance * d.gamma_high) << key;
    EXPECT_LE(d.relative_residual, 1e-10) << key;
    EXPECT_GE(d.min_eigenvalue_P, 0.0) << key;
    // gamma* is the infimum over all stabilising state feedbacks, and the gain
    // at gamma achieves ||T_hw|| <= gamma: gamma* <= ||T_hw|| <= gamma.
    const StateSpace tzw{p.A + p.B * d.F, p.E, p.C + p.D * d.F, Eigen::MatrixXd::Zero(p.C.rows(), p.E.cols())};
    const HinfNorm nrm = hinf_norm(tzw);
    EXPECT_LE(nrm.upper, d.gamma) << key;
    EXPECT_GE(nrm.lower, d.gamma_low) << key;
  }
}

TEST(HinfStateFeedback, Subsystem2WithTheLegibleWeightsStatesItsResidual) {
  // docs/model-reconstruction.md: the weights legible in the OCR give
  // gamma2* = 0.08163 (published 0.0731); the report carries this difference.
  const HinfDesign d = design_hinf_state_feedback(testing::helion_problem("subsystem_2"),
                                                  testing::helion_subsystem_spec("subsystem_2").gamma_search);
  EXPECT_NEAR(d.gamma_star, 0.08163, 1e-4);
  EXPECT_GT(std::abs(d.gamma_star - 0.0731) / 0.0731, 0.01);
}

TEST(HinfStateFeedback, SingularDtDIsReportedInWords) {
  HinfProblem p = testing::helion_problem("subsystem_1");
  p.D.col(1).setZero();
  const RegularityCheck c = check_regular_problem(p);
  EXPECT_FALSE(c.dtd_full_rank);
  ASSERT_FALSE(c.violations.empty());
  EXPECT_NE(c.violations[0].find("D_12'D_12 is singular"), std::string::npos);
  EXPECT_THROW(design_hinf_state_feedback(p), DesignError);
}

TEST(HinfStateFeedback, NonStabilisablePlantIsReported) {
  HinfProblem p = scalar_problem(1.0);
  p.B.setZero();
  p.D << 0, 1;
  const RegularityCheck c = check_regular_problem(p);
  EXPECT_FALSE(c.stabilisable);
  EXPECT_NE(c.violations.at(0).find("not stabilisable"), std::string::npos);
}

TEST(HinfStateFeedback, ImaginaryAxisZeroIsReported) {
  // x' = u + w, h = (0 x, u): the integrator is invisible in h.
  HinfProblem p = scalar_problem(0.0);
  p.C.setZero();
  const RegularityCheck c = check_regular_problem(p);
  EXPECT_TRUE(c.stabilisable);
  EXPECT_FALSE(c.no_imaginary_axis_zeros);
  EXPECT_NE(c.violations.at(0).find("invariant zero on the imaginary axis"), std::string::npos);
}

TEST(HinfStateFeedback, NoFeasibleGammaBelowTheBound) {
  GammaSearchOptions o;
  o.upper_bound = 1.0;  // gamma1* = 1.4516
  try {
    design_hinf_state_feedback(testing::helion_problem("subsystem_1"), o);
    FAIL() << "expected a DesignError";
  } catch (const DesignError& e) {
    EXPECT_NE(std::string(e.what()).find("no feasible gamma below the search bound"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hfc
