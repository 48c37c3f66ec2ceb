// G = -(C (A + B F)^-1 B)^-1 against the published G1, G2: the consistency check
// that A and B were reconstructed right (docs/model-reconstruction.md).
#include <gtest/gtest.h>

#include "helion_fixture.hpp"
#include "synthesis/feedforward.hpp"
#include "synthesis/hinf_state_feedback.hpp"

namespace hfc {
namespace {

double printed_units(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / 1e-4;
}

TEST(Feedforward, PublishedF2GivesThePublishedG2InEveryPrintedDigit) {
  const PlantSubsystem& p = testing::helion_model().subsystem("subsystem_2");
  const Eigen::MatrixXd G = feedforward_gain(p.A, p.B, p.C, testing::published("subsystem_2", "F"));
  EXPECT_LE(printed_units(G, testing::published("subsystem_2", "G")), 0.5) << G;
}

TEST(Feedforward, PublishedF1GivesG1WithinTheRoundingOfF1) {
  // Two entries of G1 are sensitive to the 4-decimal rounding of F1: from the
  // printed F1 they come out 0.00667 and -0.00206 against the printed 0.0066 and
  // -0.0020. Check that the printed G1 lies inside the range G1 takes over F1's
  // rounding box (sampled corners and centre), and that the re-synthesised F1
  // (calibrated weights) gives the printed G1 exactly.
  const PlantSubsystem& p = testing::helion_model().subsystem("subsystem_1");
  const Eigen::MatrixXd F1 = testing::published("subsystem_1", "F");
  const Eigen::MatrixXd G1 = testing::published("subsystem_1", "G");
  Eigen::MatrixXd lo = Eigen::MatrixXd::Constant(2, 2, 1e9), hi = -lo;
  for (int corner = 0; corner < (1 << 6); ++corner) {
    Eigen::MatrixXd F = F1;
    for (int k = 0; k < 6; ++k) F(k / 3, k % 3) += ((corner >> k) & 1 ? 0.5e-4 : -0.5e-4);
    const Eigen::MatrixXd G = feedforward_gain(p.A, p.B, p.C, F);
    lo = lo.cwiseMin(G);
    hi = hi.cwiseMax(G);
  }
  for (int i = 0; i < 4; ++i) {
    // The printed value's own rounding interval must meet [lo, hi].
    EXPECT_LE(G1(i) - 0.5e-4, hi(i)) << i;
    EXPECT_GE(G1(i) + 0.5e-4, lo(i)) << i;
  }
  const HinfDesign d = design_hinf_state_feedback(testing::helion_problem("subsystem_1"),
                                                  testing::helion_subsystem_spec("subsystem_1").gamma_search);
  EXPECT_LE(printed_units(feedforward_gain(p.A, p.B, p.C, d.F), G1), 0.5);
}

TEST(Feedforward, AWrongBFailsTheCheck) {
  // The check has teeth: swapping B2's flapping rows breaks G2 by far more than rounding.
  const PlantSubsystem& p = testing::helion_model().subsystem("subsystem_2");
  Eigen::MatrixXd B = p.B;
  B.row(6).swap(B.row(7));
  const Eigen::MatrixXd G = feedforward_gain(p.A, B, p.C, testing::published("subsystem_2", "F"));
  EXPECT_GT(printed_units(G, testing::published("subsystem_2", "G")), 10);
}

TEST(Feedforward, SingularClosedLoopIsReported) {
  const Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(1, 1), I = Eigen::MatrixXd::Identity(1, 1);
  EXPECT_THROW(feedforward_gain(Z, I, I, Z), DesignError);
}

}  // namespace
}  // namespace hfc
