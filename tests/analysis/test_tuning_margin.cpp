// eq. (2.19)-(2.23) on the published Subsystem-1 design.
#include <gtest/gtest.h>

#include "analysis/hinf_norm.hpp"
#include "analysis/loops.hpp"
#include "analysis/tuning_margin.hpp"
#include "helion_fixture.hpp"

namespace hfc {
namespace {

StateSpace published_gin1() {
  const PlantSubsystem& p = testing::helion_model().subsystem("subsystem_1");
  return append_integrator(closed_inner_loop(p.A, p.B, p.C, testing::published("subsystem_1", "F"),
                                             testing::published("subsystem_1", "G")));
}

TEST(TuningMargin, PublishedSubsystem1Margin) {
  const TuningMargin t = tuning_margin(published_gin1(), 1.5);
  // Acceptance: within 1 % of the thesis's 0.6986 and 1.4315. (Computed:
  // 0.69570 and 1.4374, 0.4 % off; the thesis read a grid on (0, 10000).)
  EXPECT_NEAR(t.g22.value(), 0.6986, 0.01 * 0.6986);
  EXPECT_NEAR(t.admissible_delta, 1.4315, 0.01 * 1.4315);
  // At DC G22 = -I/k_p, so ||G22|| >= 1/k_p, and the peak lies above DC.
  EXPECT_GE(t.g22.value(), 1 / 1.5);
  EXPECT_GT(t.g22.peak_frequency, 0.0);
  // Grid cross-check: the grid can only find less, and not much less here.
  const StateSpace g22 = deviation_loop_g22(published_gin1(), 1.5 * Eigen::MatrixXd::Identity(2, 2));
  const HinfNorm grid = grid_peak_gain(g22, 1e-3, 1e4, 4000);
  EXPECT_LE(grid.lower, t.g22.upper);
  EXPECT_GE(grid.lower, t.g22.lower * (1 - 1e-4));
}

TEST(TuningMargin, KpVerdicts) {
  const StateSpace g = published_gin1();
  const TuningMargin t = tuning_margin(g, 1.5);
  const KpVerdict inside = assess_kp(g, t, Eigen::Vector2d(0.5, 0.7));
  EXPECT_TRUE(inside.inside_guaranteed_box);
  EXPECT_DOUBLE_EQ(inside.max_deviation, 1.0);
  EXPECT_TRUE(inside.stable);
  const KpVerdict outside = assess_kp(g, t, Eigen::Vector2d(3.0, 1.5));  // deviation 1.5 > 1.437
  EXPECT_FALSE(outside.inside_guaranteed_box);
  EXPECT_NE(outside.verdict.find("NOT guaranteed"), std::string::npos);
  EXPECT_TRUE(outside.stable);  // conservative bound: stable anyway (k in (0, inf) for K = kI too)
  const KpVerdict unstable = assess_kp(g, t, Eigen::Vector2d(-1.0, 0.7));
  EXPECT_FALSE(unstable.inside_guaranteed_box);
  EXPECT_FALSE(unstable.stable);
}

TEST(TuningMargin, UnstableNominalLoopIsRejected) {
  EXPECT_THROW(tuning_margin(published_gin1(), -1.0), DesignError);
}

}  // namespace
}  // namespace hfc
