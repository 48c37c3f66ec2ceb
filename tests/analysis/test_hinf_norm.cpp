// The exact H-infinity norm against closed forms, a frequency grid and SLICOT AB13DD.
#include <gtest/gtest.h>

#include "analysis/frequency_response.hpp"
#include "analysis/hinf_norm.hpp"
#include "oracle/slicot.hpp"
#include "random_systems.hpp"

namespace hfc {
namespace {

TEST(HinfNorm, LightlyDampedResonanceClosedForm) {
  // w_n^2 / (s^2 + 2 z w_n s + w_n^2): peak 1 / (2 z sqrt(1 - z^2)) at w_n sqrt(1 - 2 z^2).
  const double z = 0.05, wn = 3.0;
  StateSpace s{Eigen::MatrixXd(2, 2), Eigen::MatrixXd(2, 1), Eigen::MatrixXd(1, 2), Eigen::MatrixXd::Zero(1, 1)};
  s.A << 0, 1, -wn * wn, -2 * z * wn;
  s.B << 0, wn * wn;
  s.C << 1, 0;
  const HinfNorm n = hinf_norm(s, 1e-10);
  EXPECT_NEAR(n.value(), 1 / (2 * z * std::sqrt(1 - z * z)), 1e-8);
  EXPECT_NEAR(n.peak_frequency, wn * std::sqrt(1 - 2 * z * z), 1e-4);
  EXPECT_LE(n.upper - n.lower, 2e-10 * n.lower * 1.0001);
}

TEST(HinfNorm, UnstableSystemIsRejected) {
  StateSpace s{Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1),
               Eigen::MatrixXd::Zero(1, 1)};
  EXPECT_THROW(hinf_norm(s), DesignError);
}

class HinfNormRandom : public ::testing::TestWithParam<int> {};

// Tolerance 1e-8 relative: both methods converge to 1e-10; the rest is the
// conditioning of the singular value at the peak.
TEST_P(HinfNormRandom, MatchesSlicotAndBoundsTheGrid) {
  const int n = GetParam();
  for (int trial = 0; trial < 3; ++trial) {
    std::mt19937 rng(100 * n + trial);
    const StateSpace s = testing::random_stable_system(rng, n, 3, 2, trial == 1);
    const HinfNorm ours = hinf_norm(s, 1e-10);
    const oracle::SlicotNorm ref = oracle::slicot_linf_norm(s.A, s.B, s.C, s.D, 1e-10);
    EXPECT_NEAR(ours.value(), ref.value, 1e-8 * ref.value) << "n=" << n << " trial " << trial;
    // A grid can only find less.
    const HinfNorm grid = grid_peak_gain(s, 1e-3, 1e3, 2000);
    EXPECT_LE(grid.lower, ours.upper * (1 + 1e-12));
    // And the reported peak frequency attains the reported value.
    EXPECT_NEAR(sigma_max(s, ours.peak_frequency), ours.lower, 1e-12 * ours.lower);
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, HinfNormRandom, ::testing::Values(3, 8, 11, 16, 32, 64));

}  // namespace
}  // namespace hfc
