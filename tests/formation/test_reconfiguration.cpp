// Reconfiguration between shapes (synthesis/formation/reconfiguration.hpp):
// the segment distance against dense sampling, the assignment's clearance
// recomputed independently, the steps, and the refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "error_message.hpp"
#include "formation/exhaustive_assignment.hpp"
#include "synthesis/formation/formation_shape.hpp"
#include "synthesis/formation/reconfiguration.hpp"

namespace hfc::formation {
namespace {

// The least distance between two segments by sampling each at m + 1 points: an
// upper bound on the true one, above it by at most the larger sampling step.
double sampled_segment_distance(const Eigen::Vector2d& a0, const Eigen::Vector2d& a1, const Eigen::Vector2d& b0, const Eigen::Vector2d& b1, int m) {
  double d = INFINITY;
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= m; ++j) {
      const double s = static_cast<double>(i) / m, t = static_cast<double>(j) / m;
      d = std::min(d, ((a0 + s * (a1 - a0)) - (b0 + t * (b1 - b0))).norm());
    }
  return d;
}

// Property, 2 000 random pairs of segments (crossing, parallel, collinear and
// degenerate ones among them): the closed form is never above the sampled
// distance and at most one sampling step below it.
TEST(Reconfiguration, TheSegmentDistanceAgreesWithSampling) {
  std::mt19937_64 rng(1801);
  std::uniform_real_distribution<double> c(-20, 20);
  auto pt = [&] { return Eigen::Vector2d(std::round(c(rng)), std::round(c(rng))); };  // integers: collinear and shared points occur
  int crossing = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector2d a0 = pt(), a1 = trial % 10 == 0 ? a0 : pt(), b0 = pt(), b1 = pt();
    const double d = segment_distance(a0, a1, b0, b1), m = 200;
    const double sampled = sampled_segment_distance(a0, a1, b0, b1, static_cast<int>(m));
    const double step = std::max((a1 - a0).norm(), (b1 - b0).norm()) / m;
    ASSERT_LE(d, sampled + 1e-12) << trial;
    ASSERT_GE(d, sampled - step - 1e-12) << trial;
    EXPECT_NEAR(segment_distance(b0, b1, a0, a1), d, 1e-12);  // symmetric
    crossing += d == 0;
  }
  EXPECT_GT(crossing, 100);  // the crossing case is exercised
}

// The wedge of data/gainsets/wedge_4.json (40 m) into a column 20 m apart: the
// plan's paths are the clearance apart (recomputed by sampling), no clear
// assignment has a shorter longest path (recomputed over every permutation),
// and the steps are equal, at most step_max_m, ending on the new slots.
TEST(Reconfiguration, TheWedgeIntoAColumnKeepsEveryPathApart) {
  const auto from = follower_offsets({ShapeKind::Wedge, 4, 40, 0}), to = follower_offsets({ShapeKind::Column, 4, 20, 0});
  const double clearance = 13.6, step = 8;
  const ReconfigurationPlan p = plan_reconfiguration(from, to, step, clearance);
  ASSERT_EQ(p.slot_of.size(), 4u);
  std::vector<int> sorted = p.slot_of;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<int>{0, 1, 2, 3}));
  auto path_end = [&](const std::vector<int>& perm, std::size_t k) { return to[static_cast<std::size_t>(perm[k])]; };
  double least = INFINITY;
  for (std::size_t k = 0; k < 4; ++k)
    for (std::size_t l = k + 1; l < 4; ++l) least = std::min(least, sampled_segment_distance(from[k], path_end(p.slot_of, k), from[l], path_end(p.slot_of, l), 400));
  EXPECT_GE(least, clearance);
  EXPECT_NEAR(least, p.least_pair_distance_m, 0.2);  // within the sampling step (at most 62 m / 400)
  EXPECT_GE(p.least_leader_distance_m, clearance);
  // No clear permutation is shorter in its longest path.
  std::vector<int> perm(4);
  std::iota(perm.begin(), perm.end(), 0);
  do {
    double longest = 0, l2 = INFINITY;
    for (std::size_t k = 0; k < 4; ++k) {
      longest = std::max(longest, (path_end(perm, k) - from[k]).norm());
      for (std::size_t l = k + 1; l < 4; ++l) l2 = std::min(l2, sampled_segment_distance(from[k], path_end(perm, k), from[l], path_end(perm, l), 200));
    }
    if (l2 >= clearance + 0.5) { EXPECT_GE(longest, p.longest_path_m - 1e-9) << perm[0] << perm[1] << perm[2] << perm[3]; }
  } while (std::next_permutation(perm.begin(), perm.end()));
  // Steps.
  EXPECT_EQ(p.steps, static_cast<int>(std::ceil(p.longest_path_m / step)));
  ASSERT_EQ(p.offsets.size(), static_cast<std::size_t>(p.steps));
  for (std::size_t k = 0; k < 4; ++k) {
    Eigen::Vector2d at = from[k];
    for (const auto& s : p.offsets) {
      EXPECT_LE((s[k] - at).norm(), step + 1e-9);
      at = s[k];
    }
    EXPECT_EQ(at, path_end(p.slot_of, k));  // exactly the new slot
  }
}

TEST(Reconfiguration, ImpossibleClearanceAndBadInputsAreRefusedByName) {
  auto refusal = [](auto&& call) {
    const std::string m = testing::invalid_argument_message(call);
    EXPECT_FALSE(m.empty()) << "accepted";
    return m;
  };
  const auto from = follower_offsets({ShapeKind::Wedge, 4, 40, 0}), to = follower_offsets({ShapeKind::Column, 4, 10, 0});
  // Column slots 10 m apart cannot keep 13.6 m between two paths' ends.
  EXPECT_NE(refusal([&] { plan_reconfiguration(from, to, 8, 13.6); }).find("no assignment keeps the paths"), std::string::npos);
  EXPECT_NE(refusal([&] { plan_reconfiguration(from, to, 8, 13.6); }).find("and follower"), std::string::npos);
  EXPECT_NE(refusal([&] { plan_reconfiguration(from, {to[0]}, 8, 3); }).find("to: 1 slots for 4 followers"), std::string::npos);
  EXPECT_NE(refusal([&] { plan_reconfiguration({}, {}, 8, 3); }).find("from: 1 to 15 followers"), std::string::npos);
  EXPECT_NE(refusal([&] { plan_reconfiguration(std::vector<Eigen::Vector2d>(16, Eigen::Vector2d(1, 1)), std::vector<Eigen::Vector2d>(16, Eigen::Vector2d(2, 2)), 8, 3); })
                .find("from: 1 to 15 followers"),
            std::string::npos);
  EXPECT_NE(refusal([&] { plan_reconfiguration(from, to, 0, 3); }).find("step_max_m"), std::string::npos);
  EXPECT_NE(refusal([&] { plan_reconfiguration(from, to, 8, NAN); }).find("clearance_m"), std::string::npos);
  auto bad = to;
  bad[2].x() = INFINITY;
  EXPECT_NE(refusal([&] { plan_reconfiguration(from, bad, 8, 3); }).find("to[2]"), std::string::npos);
  // A path through the leader: one follower from ahead to behind.
  EXPECT_NE(refusal([&] { plan_reconfiguration({Eigen::Vector2d(20, 0)}, {Eigen::Vector2d(-20, 0)}, 8, 3); }).find("and the leader"), std::string::npos);
}

// Property: on every shape into every other (2 to 7 followers, spacings 15 to
// 50 m, headings 0 and 0.4 rad: symmetric shapes, so ties in length abound)
// and on random slot sets, the branch and bound takes the exhaustive search's
// assignment, and refuses exactly where it finds none clear, naming the same
// least distance.
TEST(Reconfiguration, TheBranchAndBoundTakesTheExhaustiveSearchsAssignment) {
  const ShapeKind kinds[] = {ShapeKind::LineAbreast, ShapeKind::Echelon, ShapeKind::Column, ShapeKind::Wedge, ShapeKind::Ring};
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> c(-60, 60), clearance(3, 25);
  int clear = 0, refused = 0;
  auto check = [&](const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to, double cl, const std::string& what) {
    const Exhaustive e = exhaustive_assignment(from, to, cl);
    try {
      const ReconfigurationPlan p = plan_reconfiguration(from, to, 5, cl);
      EXPECT_TRUE(e.clear) << what << ": the branch and bound found a clear assignment the exhaustive search did not";
      EXPECT_EQ(p.slot_of, e.slot_of) << what;
      ++clear;
    } catch (const std::invalid_argument& x) {
      EXPECT_FALSE(e.clear) << what << ": " << x.what();
      EXPECT_NE(std::string(x.what()).find("the best comes " + std::to_string(e.nearest_least) + " m close"), std::string::npos) << what << ": " << x.what();
      ++refused;
    }
  };
  for (int n = 2; n <= 7; ++n)
    for (const ShapeKind a : kinds)
      for (const ShapeKind b : kinds)
        for (const double spacing : {15.0, 30.0, 50.0}) {
          if (n < 3 && (a == ShapeKind::Ring || b == ShapeKind::Ring)) continue;
          const auto from = follower_offsets({a, n, 40, 0}), to = follower_offsets({b, n, spacing, n % 2 ? 0.4 : 0.0});
          check(from, to, 10 + spacing / 5, to_string(a) + " -> " + to_string(b) + " " + std::to_string(n) + " at " + std::to_string(spacing));
        }
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t n = 2 + static_cast<std::size_t>(trial % 6);
    std::vector<Eigen::Vector2d> from(n), to(n);
    for (std::size_t k = 0; k < n; ++k) from[k] = Eigen::Vector2d(c(rng), c(rng)), to[k] = Eigen::Vector2d(c(rng), c(rng));
    check(from, to, clearance(rng) / 3, "random " + std::to_string(trial));
  }
  EXPECT_GT(clear, 100);  // both outcomes are exercised
  EXPECT_GT(refused, 100);
}

// Beyond the exhaustive search's reach: a ring of 15 widened into a larger
// ring and a line abreast of 12 into a wedge, planned, their paths recomputed
// clear by sampling.
TEST(Reconfiguration, FifteenFollowersArePlanned) {
  for (const auto& [a, b] : {std::pair{ShapeKind::Ring, ShapeKind::Ring}, std::pair{ShapeKind::LineAbreast, ShapeKind::Wedge}}) {
    const int n = a == ShapeKind::Ring ? 15 : 12;
    const auto from = follower_offsets({a, n, 40, 0}), to = follower_offsets({b, n, 60, 0});
    const ReconfigurationPlan p = plan_reconfiguration(from, to, 5, 12);
    ASSERT_EQ(p.slot_of.size(), static_cast<std::size_t>(n));
    double least = INFINITY;
    for (std::size_t k = 0; k < p.slot_of.size(); ++k)
      for (std::size_t l = k + 1; l < p.slot_of.size(); ++l)
        least = std::min(least, sampled_segment_distance(from[k], to[static_cast<std::size_t>(p.slot_of[k])], from[l], to[static_cast<std::size_t>(p.slot_of[l])], 100));
    EXPECT_GE(least, 12) << to_string(a) << " -> " << to_string(b);
    EXPECT_NEAR(least, p.least_pair_distance_m, 1.0);  // within the sampling step
  }
  // And refused where none is clear (a line abreast of 15 into a column 10 m apart converges on the centre line).
  const std::string m = testing::invalid_argument_message(
      [] { plan_reconfiguration(follower_offsets({ShapeKind::LineAbreast, 15, 40, 0}), follower_offsets({ShapeKind::Column, 15, 10, 0}), 5, 12); });
  EXPECT_NE(m.find("no assignment keeps the paths"), std::string::npos) << m;
}

}  // namespace
}  // namespace hfc::formation
