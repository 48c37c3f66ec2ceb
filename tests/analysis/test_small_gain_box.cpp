// The onboard small-gain box (flight/small_gain_box.hpp) against the design's
// own computation (analysis/tuning_margin.hpp, Bruinsma-Steinbuch): on the
// published Subsystem-1 design and on random stable systems. The onboard bound
// must never be below the exact norm (it is what makes the onboard box sound)
// and must be within 1e-5 of it (bisection stops at 1e-7 relative; the
// near-axis tolerance may add a little).
#include <gtest/gtest.h>

#include <random>

#include "analysis/hinf_norm.hpp"
#include "analysis/loops.hpp"
#include "analysis/tuning_margin.hpp"
#include "flight/small_gain_box.hpp"
#include "helion_fixture.hpp"

namespace hfc {
namespace {

TEST(SmallGainBox, OnboardBoxEqualsTheDesignsOnThePublishedSubsystem1) {
  const PlantSubsystem& p = testing::helion_model().subsystem("subsystem_1");
  const Eigen::MatrixXd F = testing::published("subsystem_1", "F"), G = testing::published("subsystem_1", "G");
  const TuningMargin design = tuning_margin(append_integrator(closed_inner_loop(p.A, p.B, p.C, F, G)), 1.5);
  const flight::SmallGainBox onboard = flight::small_gain_box(p.A + p.B * F, p.B, p.C, G, 1.5);
  ASSERT_TRUE(onboard.nominal_stable);
  EXPECT_GE(onboard.g22_norm, design.g22.lower * (1 - 1e-12));
  EXPECT_LE(onboard.g22_norm, design.g22.upper * (1 + 1e-5));
  EXPECT_NEAR(onboard.radius, design.admissible_delta, 1e-5 * design.admissible_delta);
  // Not stable with a negative centre: the box does not apply.
  EXPECT_FALSE(flight::small_gain_box(p.A + p.B * F, p.B, p.C, G, -1.0).nominal_stable);
}

TEST(SmallGainBox, OnboardNormBoundsTheExactNormOnRandomStableSystems) {
  std::mt19937 rng(20261217);
  std::normal_distribution<double> nd(0, 1);
  std::uniform_int_distribution<int> size(1, 6), io(1, 3);
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = size(rng), m = io(rng), q = io(rng);
    Eigen::MatrixXd A(n, n), B(n, m), C(q, n);
    A = A.unaryExpr([&](double) { return nd(rng); });
    B = B.unaryExpr([&](double) { return nd(rng); });
    C = C.unaryExpr([&](double) { return nd(rng); });
    // Shift to stable, some lightly damped: abscissa between -0.05 and -1.
    const double abscissa = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().real().maxCoeff();
    A -= (abscissa + 0.05 + 0.95 * std::uniform_real_distribution<double>(0, 1)(rng)) * Eigen::MatrixXd::Identity(n, n);
    const HinfNorm exact = hinf_norm(StateSpace{A, B, C, Eigen::MatrixXd::Zero(q, m)});
    const double bound = flight::hinf_norm_upper_bound(A, B, C);
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_GE(bound, exact.lower * (1 - 1e-12));
    EXPECT_LE(bound, exact.upper * (1 + 1e-5));
    ++compared;
  }
  EXPECT_EQ(compared, 60);
  // Refusals: not Hurwitz, or sizes that do not conform.
  EXPECT_TRUE(std::isinf(flight::hinf_norm_upper_bound(Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Ones(2, 1), Eigen::MatrixXd::Ones(1, 2))));
  EXPECT_TRUE(std::isinf(flight::hinf_norm_upper_bound(-Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Ones(3, 1), Eigen::MatrixXd::Ones(1, 2))));
}

}  // namespace
}  // namespace hfc
