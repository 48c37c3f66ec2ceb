// Formation shapes as data and the certified separation bound between two
// followers' cells (synthesis/formation/formation_shape.hpp, cell_separation.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "error_message.hpp"
#include "synthesis/formation/cell_separation.hpp"
#include "synthesis/formation/formation_shape.hpp"

namespace hfc::formation {
namespace {

double nearest_pair(const std::vector<Eigen::Vector2d>& pts) {
  double d = INFINITY;
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = i + 1; j < pts.size(); ++j) d = std::min(d, (pts[i] - pts[j]).norm());
  return d;
}

TEST(FormationShape, EveryShapeSpacesItsSlotsAsStated) {
  for (const auto kind : {ShapeKind::LineAbreast, ShapeKind::Echelon, ShapeKind::Column, ShapeKind::Wedge, ShapeKind::Ring})
    for (int n : {1, 2, 3, 8}) {
      FormationShape s{kind, n, 12.0, 0.7};
      auto slots = follower_offsets(s);
      ASSERT_EQ(slots.size(), static_cast<std::size_t>(n));
      if (kind != ShapeKind::Ring) slots.push_back(Eigen::Vector2d::Zero());  // the leader
      if (slots.size() > 1) { EXPECT_NEAR(nearest_pair(slots), 12.0, 1e-9) << to_string(kind) << " n=" << n; }
      EXPECT_EQ(parse_shape_kind(to_string(kind)), kind);
    }
}

TEST(FormationShape, SlotsAreLaidOutForTheLeadersHeading) {
  // Heading east (pi/2): the column lies to the west, the first abreast slot to the south (the right).
  const auto column = follower_offsets({ShapeKind::Column, 2, 10, M_PI / 2});
  EXPECT_NEAR(column[0].x(), 0, 1e-12);
  EXPECT_NEAR(column[0].y(), -10, 1e-12);
  EXPECT_NEAR(column[1].y(), -20, 1e-12);
  const auto abreast = follower_offsets({ShapeKind::LineAbreast, 2, 10, M_PI / 2});
  EXPECT_NEAR(abreast[0].x(), -10, 1e-12);
  EXPECT_NEAR(abreast[1].x(), 10, 1e-12);
}

TEST(FormationShape, BadShapesAreRefusedWithTheFieldNamed) {
  auto message = [](const FormationShape& s) { return testing::invalid_argument_message([&] { follower_offsets(s); }); };
  EXPECT_NE(message({ShapeKind::Ring, 0, 10, 0}).find("shape.followers"), std::string::npos);
  EXPECT_NE(message({ShapeKind::Ring, 3, -1, 0}).find("shape.spacing_m"), std::string::npos);
  EXPECT_NE(message({ShapeKind::Ring, 3, NAN, 0}).find("shape.spacing_m"), std::string::npos);
  EXPECT_NE(message({ShapeKind::Ring, 3, 5, INFINITY}).find("shape.heading_rad"), std::string::npos);
  EXPECT_THROW(parse_shape_kind("diamond"), std::invalid_argument);
}

// Dense samples of a cell (its interior and boundary), for the brute-force references.
std::vector<Eigen::Vector2d> samples(const PolarPartition& p, const CellIndex& c, int m) {
  std::vector<Eigen::Vector2d> s;
  for (int i = 0; i <= m; ++i)
    for (int k = 0; k <= m; ++k) {
      const double r = p.r(c.ring) + (p.r(c.ring + 1) - p.r(c.ring)) * i / m;
      const double t = p.theta(c.sector) + (p.theta(c.sector + 1) - p.theta(c.sector)) * k / m;
      s.emplace_back(r * std::cos(t), r * std::sin(t));
    }
  return s;
}

TEST(CellSeparation, ExactDistanceAgreesWithDenseSampling) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-30, 30);
  for (const PolarPartition& p : {PolarPartition(20, 3, 8, CountConvention::Cells), PolarPartition(12, 2, 2, CountConvention::Cells)}) {
    const int m = 200;
    std::map<std::pair<int, int>, std::vector<Eigen::Vector2d>> cells;
    for (int trial = 0; trial < 400; ++trial) {
      const CellIndex c{1 + trial % p.rings(), 1 + (trial / 3) % p.sectors()};
      auto it = cells.find({c.ring, c.sector});
      if (it == cells.end()) it = cells.emplace(std::pair{c.ring, c.sector}, samples(p, c, m)).first;
      const Eigen::Vector2d x(u(rng), u(rng));
      double sampled = INFINITY;
      for (const auto& y : it->second) sampled = std::min(sampled, (x - y).norm());
      const double exact = distance_to_cell_exact(p, c, x);
      // Samples lie in the cell: never nearer than the exact distance; and
      // within the sampling's covering radius of it (outer arc / m, ring width / m).
      EXPECT_LE(exact, sampled + 1e-9);
      EXPECT_LE(sampled - exact, p.horizon_radius() * (p.theta(2) - p.theta(1)) / m + p.ring_width() / m + 1e-9);
      EXPECT_EQ(exact == 0, p.distance_to_cell(c, x) == 0);  // inside agrees with the partition's own test
    }
  }
}

TEST(CellSeparation, TheBoundIsNeverAboveTheTrueSeparationAndClose) {
  std::mt19937 rng(11);
  const PolarPartition p(12, 3, 8, CountConvention::Cells);
  std::uniform_real_distribution<double> u(-30, 30);
  std::uniform_int_distribution<int> ring(1, 3), sector(1, 8);
  for (int trial = 0; trial < 300; ++trial) {
    const CellIndex a{ring(rng), sector(rng)}, b{ring(rng), sector(rng)};
    const Eigen::Vector2d shift(u(rng), u(rng));
    double sampled = INFINITY;  // an upper bound of the true separation
    for (const auto& y : samples(p, a, 60)) sampled = std::min(sampled, distance_to_cell_exact(p, b, y + shift));
    const double bound = cell_separation_lower_bound(p, a, shift, b, 0.5);
    EXPECT_LE(bound, sampled + 1e-9) << "trial " << trial;
    // Conservative by at most the covering radius (0.354 m at 0.5 m resolution),
    // plus the reference sampling's own (0.17 m: 12 m x (pi/4) / 60 and 4 m / 60).
    EXPECT_GE(bound, sampled - 0.354 - 0.17) << "trial " << trial;
  }
  EXPECT_THROW(cell_separation_lower_bound(p, {1, 1}, {0, 0}, {1, 1}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace hfc::formation
