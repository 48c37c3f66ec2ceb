// analysis/obstacle_clearance.hpp: a moving set's least clearance to a
// cylinder, in closed form and by sampling (which must agree), against hand
// cases and a dense brute force over random tracks.
#include "analysis/obstacle_clearance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace hfc::analysis {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A line north at 1 m/s from the origin past a mast 10 m east of it at 100 m north.
const NominalTrack kLine = {{0, kInf, {0, 0}, {1, 0}}};
const DiscObstacle kMast{{100, 10}, 3};

TEST(ObstacleClearance, ALinePastAMastIsClearByItsDistanceLessReachAndRadius) {
  const WindowClearance c = window_clearance(kLine, {0, kInf, {0, 0}, 2}, kMast);
  EXPECT_NEAR(c.closed_m, 10 - 2 - 3, 1e-12);
  EXPECT_NEAR(c.t_s, 100, 1e-12);
  EXPECT_GE(c.sampled_m, c.closed_m - 1e-12);
  EXPECT_LE(c.sampled_m, c.closed_m + c.resolution_m + 1e-12);
  // An offset 6 m east brings the set 6 m nearer; one 20 m east puts the mast 10 m west of it.
  EXPECT_NEAR(window_clearance(kLine, {0, kInf, {0, 6}, 2}, kMast).closed_m, 4 - 5, 1e-12);
  EXPECT_NEAR(window_clearance(kLine, {0, kInf, {0, 20}, 2}, kMast).closed_m, 10 - 5, 1e-12);
}

TEST(ObstacleClearance, AWindowEndingBeforeTheMastIsJudgedAtItsEnd) {
  const WindowClearance c = window_clearance(kLine, {0, 50, {0, 0}, 2}, kMast);
  EXPECT_NEAR(c.closed_m, std::hypot(50.0, 10.0) - 5, 1e-12);
  EXPECT_NEAR(c.t_s, 50, 1e-12);
  // Starting past it: at its start.
  const WindowClearance after = window_clearance(kLine, {130, kInf, {0, 0}, 2}, kMast);
  EXPECT_NEAR(after.closed_m, std::hypot(30.0, 10.0) - 5, 1e-12);
  EXPECT_NEAR(after.t_s, 130, 1e-12);
}

TEST(ObstacleClearance, AStandingStartIsAPieceOfItsOwn) {
  // At (95, 10) until 20 s, then north: the closest point is the start, 5 m from the mast's centre.
  const NominalTrack track = {{0, 20, {95, 10}, {0, 0}}, {20, kInf, {95, 10}, {0, -1}}};
  const WindowClearance c = window_clearance(track, {0, kInf, {0, 0}, 0}, kMast);
  EXPECT_NEAR(c.closed_m, 5 - 3, 1e-12);
  EXPECT_LE(c.t_s, 20);
  EXPECT_EQ(track_at(track, 25), Eigen::Vector2d(95, 5));
}

// Random tracks of one to four pieces, windows and obstacles: the closed form
// equals a brute force over 20 000 times to within the brute force's own
// resolution, and the function's sampling lies within its stated band.
TEST(ObstacleClearance, TheClosedFormEqualsADenseBruteForceOnRandomTracks) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), dur(1, 60);
  for (int trial = 0; trial < 300; ++trial) {
    NominalTrack track;
    double t = 0;
    Eigen::Vector2d p(50 * u(rng), 50 * u(rng));
    const int pieces = 1 + static_cast<int>((u(rng) + 1) * 2) % 4;
    for (int i = 0; i < pieces; ++i) {
      const double d = dur(rng);
      Eigen::Vector2d v(3 * u(rng), 3 * u(rng));
      if (v.norm() < 0.3) v = Eigen::Vector2d(0.3, 0);  // the brute force's horizon below passes every closest approach
      const bool last = i + 1 == pieces;
      track.push_back({t, last && trial % 2 ? kInf : t + d, p, v});
      p += v * d, t += d;
    }
    const double end = track.back().t1_s;
    const double from = std::max(0.0, (u(rng) + 1) * 0.3 * t);
    const double to = std::isfinite(end) ? std::min(end, from + dur(rng) * 2) : (trial % 4 == 1 ? kInf : from + dur(rng) * 2);
    const ClearanceWindow w{from, to, Eigen::Vector2d(20 * u(rng), 20 * u(rng)), 5 * (u(rng) + 1)};
    const DiscObstacle o{Eigen::Vector2d(60 * u(rng), 60 * u(rng)), 4 * (u(rng) + 1)};
    const WindowClearance c = window_clearance(track, w, o);
    const TrackPiece& last = track.back();
    const double brute_end =
        std::isfinite(to) ? to : std::max(from, last.t0_s) + 2 * (o.centre_m - w.offset_m - last.p0_m).norm() / last.v_m_s.norm() + 10;
    const int m = 20000;
    double brute = kInf, vmax = 0;
    for (const TrackPiece& piece : track) vmax = std::max(vmax, piece.v_m_s.norm());
    for (int i = 0; i <= m; ++i) {
      const double ti = from + (brute_end - from) * i / m;
      brute = std::min(brute, (track_at(track, ti) + w.offset_m - o.centre_m).norm() - w.reach_m - o.radius_m);
    }
    const double brute_resolution = vmax * (brute_end - from) / m / 2;
    SCOPED_TRACE(trial);
    EXPECT_LE(c.closed_m, brute + 1e-9);
    EXPECT_GE(c.closed_m, brute - brute_resolution - 1e-9);
    EXPECT_GE(c.sampled_m, c.closed_m - 1e-9);
    EXPECT_LE(c.sampled_m, c.closed_m + c.resolution_m + 1e-9);
  }
}

TEST(ObstacleClearance, MalformedInputIsRefusedNamingTheField) {
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message([] { window_clearance({}, {0, 1, {0, 0}, 0}, kMast); }).find("track"), std::string::npos);
  const NominalTrack gap = {{0, 10, {0, 0}, {1, 0}}, {11, kInf, {10, 0}, {1, 0}}};
  EXPECT_NE(message([&] { window_clearance(gap, {0, 1, {0, 0}, 0}, kMast); }).find("track[0]"), std::string::npos);
  const NominalTrack jump = {{0, 10, {0, 0}, {1, 0}}, {10, kInf, {12, 0}, {1, 0}}};
  EXPECT_NE(message([&] { window_clearance(jump, {0, 1, {0, 0}, 0}, kMast); }).find("where this one ends"), std::string::npos);
  EXPECT_NE(message([] { window_clearance(kLine, {5, 1, {0, 0}, 0}, kMast); }).find("window"), std::string::npos);
  EXPECT_NE(message([] { window_clearance(kLine, {-1, 1, {0, 0}, 0}, kMast); }).find("span"), std::string::npos);
  EXPECT_NE(message([] { window_clearance(kLine, {0, 1, {0, 0}, -1}, kMast); }).find("reach_m"), std::string::npos);
  EXPECT_NE(message([] { window_clearance(kLine, {0, 1, {0, 0}, 0}, {{0, 0}, NAN}); }).find("radius_m"), std::string::npos);
}

}  // namespace
}  // namespace hfc::analysis
