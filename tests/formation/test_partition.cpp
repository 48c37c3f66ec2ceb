// Polar and spherical partitions: labels, the count convention, pi_Q, and the
// multi-affine weights of Theorems 1 and 5.
#include <gtest/gtest.h>

#include <random>

#include "synthesis/formation/polar_partition.hpp"
#include "synthesis/formation/spherical_partition.hpp"

namespace hfc::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(CountConvention, FlightTestLabelsNeedTheCellsReading) {
  // Section 5.4, first flight test: R_m = 50 m, n_r = 10, n_theta = 20, the
  // follower starts at (dx, dy) = (-40, -5) "from the region R_{9,11}".
  const Eigen::Vector2d x(-40, -5);
  EXPECT_EQ(PolarPartition(50, 10, 20, CountConvention::Cells).cell_of(x), (CellIndex{9, 11}));
  EXPECT_NE(PolarPartition(50, 10, 20, CountConvention::Curves).cell_of(x), (CellIndex{9, 11}));
}

TEST(CountConvention, SphericalSimulationLabelNeedsTheCellsReading) {
  // Section 4.6.4.1: n_r = 15, n_theta = 20, n_phi = 10, follower at (-17, -18, -8)
  // "the initial state of the system is R_{8,13,5}". The text says "a sphere of
  // diameter 50 m", but the point is 26.0 m away, so the radius must be 50 m.
  const Eigen::Vector3d x(-17, -18, -8);
  EXPECT_GT(x.norm(), 25.0);
  EXPECT_EQ(SphericalPartition(50, 15, 20, 10, CountConvention::Cells).cell_of(x), (SphericalCellIndex{8, 13, 5}));
  EXPECT_NE(SphericalPartition(50, 15, 20, 10, CountConvention::Curves).cell_of(x), (SphericalCellIndex{8, 13, 5}));
}

TEST(CountConvention, ParsesAndRejects) {
  EXPECT_EQ(parse_count_convention("cells"), CountConvention::Cells);
  EXPECT_THROW(parse_count_convention("rings"), std::invalid_argument);
}

TEST(PolarPartition, BadInputNamesTheField) {
  auto message = [](auto make) {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { PolarPartition(0, 5, 13, CountConvention::Cells); }).find("R_m"), std::string::npos);
  EXPECT_NE(message([] { PolarPartition(20, 1, 13, CountConvention::Curves); }).find("n_r"), std::string::npos);
  EXPECT_NE(message([] { PolarPartition(20, 5, 1, CountConvention::Cells); }).find("n_theta"), std::string::npos);
  EXPECT_NE(message([] { SphericalPartition(20, 5, 8, 1, CountConvention::Cells); }).find("n_phi"), std::string::npos);
}

TEST(PolarPartition, ProjectionOntoElements) {
  const PolarPartition p(20, 5, 12, CountConvention::Cells);  // 4 m rings, 30 deg sectors
  auto polar = [](double r, double deg) { return Eigen::Vector2d(r * std::cos(deg * kPi / 180), r * std::sin(deg * kPi / 180)); };
  Element e = p.locate(polar(6, 45));
  EXPECT_EQ(e.kind, ElementKind::Cell);
  EXPECT_EQ(e.cell, (CellIndex{2, 2}));
  e = p.locate(polar(8, 45));  // the arc between rings 2 and 3
  EXPECT_EQ(e.kind, ElementKind::Detection);
  EXPECT_EQ(e.cell, (CellIndex{2, 2}));
  EXPECT_EQ(e.neighbour, (CellIndex{3, 2}));
  e = p.locate(polar(6, 60));  // the ray between sectors 2 and 3
  EXPECT_EQ(e.kind, ElementKind::Detection);
  EXPECT_EQ(e.cell, (CellIndex{2, 2}));
  EXPECT_EQ(e.neighbour, (CellIndex{2, 3}));
  e = p.locate(polar(6, 0));  // theta wraps: sector 12 | sector 1
  EXPECT_EQ(e.kind, ElementKind::Detection);
  EXPECT_EQ(e.cell, (CellIndex{2, 12}));
  EXPECT_EQ(e.neighbour, (CellIndex{2, 1}));
  EXPECT_EQ(p.locate(polar(8, 60)).kind, ElementKind::Vertex);
  EXPECT_EQ(p.locate(Eigen::Vector2d::Zero()).kind, ElementKind::Vertex);
  EXPECT_EQ(p.locate(polar(20, 45)).kind, ElementKind::Horizon);
  EXPECT_EQ(p.locate(polar(21, 45)).kind, ElementKind::Outside);
  EXPECT_EQ(p.across({1, 12}, 0, 1), (CellIndex{1, 1}));
  EXPECT_EQ(p.across({1, 3}, -1, 0).ring, 0);
}

TEST(MultiAffine, PartitionOfUnityNonNegativityAndVertexReproduction) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int k = 0; k < 1000; ++k) {
    const auto w = multi_affine_weights(u01(rng), u01(rng));
    double sum = 0;
    for (double x : w) {
      EXPECT_GE(x, 0.0);
      sum += x;
    }
    EXPECT_NEAR(sum, 1.0, 1e-15);
    const auto w3 = multi_affine_weights_3d(u01(rng), u01(rng), u01(rng));
    sum = 0;
    for (double x : w3) {
      EXPECT_GE(x, 0.0);
      sum += x;
    }
    EXPECT_NEAR(sum, 1.0, 1e-15);
  }
  const PolarPartition p(20, 5, 13, CountConvention::Cells);
  const std::array<Eigen::Vector2d, 4> u = {Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1), Eigen::Vector2d(-1, 2),
                                            Eigen::Vector2d(0.5, -0.5)};
  for (const CellIndex c : {CellIndex{2, 5}, CellIndex{4, 13}}) {
    for (int m = 0; m < 4; ++m) {
      // Vertex reproduction; nudge off the vertex in theta so atan2 picks this cell's side.
      const Eigen::Vector2d v = p.vertex(c, m);
      const double rr = v.norm(), th = p.theta(c.sector + ((m >> 1) & 1)) + (((m >> 1) & 1) ? -1e-12 : 1e-12);
      EXPECT_LT((interpolate(p, c, u, Eigen::Vector2d(rr * std::cos(th), rr * std::sin(th))) - u[m]).norm(), 1e-9);
    }
  }
  // Multi-affine in (r, theta): along a ray the field is affine in r.
  const CellIndex c{3, 2};
  const double th = p.theta(2) + 0.3 * p.sector_width();
  auto at = [&](double rr) { return interpolate(p, c, u, Eigen::Vector2d(rr * std::cos(th), rr * std::sin(th))); };
  EXPECT_LT((at(9) - 0.5 * (at(8.5) + at(9.5))).norm(), 1e-12);
}

TEST(SphericalPartition, VerticesAndLocalCoordinates) {
  const SphericalPartition s(50, 15, 20, 10, CountConvention::Cells);
  const SphericalCellIndex c{8, 13, 5};
  for (int m = 0; m < 8; ++m) {
    const Eigen::Vector3d l = s.local_coordinates(c, s.vertex(c, m));
    EXPECT_NEAR(l[0], m & 1, 1e-12);
    EXPECT_NEAR(l[1], (m >> 1) & 1, 1e-9);
    EXPECT_NEAR(l[2], (m >> 2) & 1, 1e-9);
  }
  // phi is measured from the upward vertical of the NED frame.
  EXPECT_NEAR(SphericalPartition::spherical({0, 0, -5})[2], 0.0, 1e-15);
  EXPECT_NEAR(SphericalPartition::spherical({0, 0, 5})[2], kPi, 1e-15);
}

// The detector's hysteresis measures how far the estimate has left a cell,
// and must not overstate it. Against the distance to a dense sampling of the
// cell's boundary (h: the largest gap between samples): never more than the
// true distance, exact for a radial excess alone, and at least
// 1/sqrt(dimension) of it at corners (less 2 % for the cells' curvature).
TEST(PolarPartition, DistanceToACellAgainstDenseBoundarySampling) {
  const PolarPartition p(50, 10, 20, CountConvention::Cells);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  constexpr int kSamples = 2000;
  for (int trial = 0; trial < 300; ++trial) {
    const CellIndex c{1 + static_cast<int>(u(rng) * 10), 1 + static_cast<int>(u(rng) * 20)};
    const double r0 = p.r(c.ring), r1 = p.r(c.ring + 1), t0 = p.theta(c.sector), t1 = p.theta(c.sector + 1);
    // A point up to 6 m around the cell's middle ring.
    const double rm = 0.5 * (r0 + r1) + (u(rng) - 0.5) * 12, tm = 0.5 * (t0 + t1) + (u(rng) - 0.5) * 1.5;
    const Eigen::Vector2d x(std::max(rm, 0.0) * std::cos(tm), std::max(rm, 0.0) * std::sin(tm));
    const double d = p.distance_to_cell(c, x);
    if (p.local_coordinates(c, x).minCoeff() >= 0 && p.local_coordinates(c, x).maxCoeff() <= 1) {
      EXPECT_LT(d, 1e-9);  // inside: zero up to the polar round trip
      continue;
    }
    double sampled = INFINITY;
    for (int k = 0; k <= kSamples; ++k) {
      const double s = static_cast<double>(k) / kSamples, th = t0 + s * (t1 - t0), rr = r0 + s * (r1 - r0);
      for (const Eigen::Vector2d& b : {Eigen::Vector2d(r0 * std::cos(th), r0 * std::sin(th)), Eigen::Vector2d(r1 * std::cos(th), r1 * std::sin(th)),
                                       Eigen::Vector2d(rr * std::cos(t0), rr * std::sin(t0)), Eigen::Vector2d(rr * std::cos(t1), rr * std::sin(t1))})
        sampled = std::min(sampled, (x - b).norm());
    }
    const double h = std::max(r1 * (t1 - t0), r1 - r0) / kSamples;
    const bool angular = std::abs(std::remainder(std::atan2(x.y(), x.x()) - 0.5 * (t0 + t1), 2 * kPi)) > 0.5 * (t1 - t0);
    EXPECT_LE(d, sampled + 1e-12) << trial;
    EXPECT_GE(d, 0.98 * sampled / std::sqrt(2.0) - h) << trial;
    if (!angular) {  // radial excess only: exact
      EXPECT_NEAR(d, sampled, h) << trial;
    }
  }
}

TEST(SphericalPartition, DistanceToACellAgainstDenseBoundarySampling) {
  const SphericalPartition p(50, 15, 20, 10, CountConvention::Cells);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  constexpr int kSamples = 120;
  for (int trial = 0; trial < 150; ++trial) {
    const SphericalCellIndex c{2 + static_cast<int>(u(rng) * 13), 1 + static_cast<int>(u(rng) * 20), 2 + static_cast<int>(u(rng) * 8)};
    const double r0 = p.r(c.ring), r1 = p.r(c.ring + 1), t0 = p.theta(c.sector), t1 = p.theta(c.sector + 1), f0 = p.phi(c.cone), f1 = p.phi(c.cone + 1);
    const Eigen::Vector3d mid = SphericalPartition::cartesian(0.5 * (r0 + r1), 0.5 * (t0 + t1), 0.5 * (f0 + f1));
    const Eigen::Vector3d x = mid + 3.0 * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 2;
    const double d = p.distance_to_cell(c, x);
    const Eigen::Vector3d l = p.local_coordinates(c, x);
    if (l.minCoeff() >= 0 && l.maxCoeff() <= 1) {
      EXPECT_LT(d, 1e-9);  // inside: zero up to the polar round trip
      continue;
    }
    double sampled = INFINITY;
    for (int a = 0; a <= kSamples; ++a)
      for (int b = 0; b <= kSamples; ++b) {
        const double sa = static_cast<double>(a) / kSamples, sb = static_cast<double>(b) / kSamples;
        const double rr = r0 + sa * (r1 - r0), th = t0 + sb * (t1 - t0), ph = f0 + sb * (f1 - f0), th2 = t0 + sa * (t1 - t0);
        for (const Eigen::Vector3d& q : {SphericalPartition::cartesian(r0, th2, ph), SphericalPartition::cartesian(r1, th2, ph),
                                         SphericalPartition::cartesian(rr, t0, ph), SphericalPartition::cartesian(rr, t1, ph),
                                         SphericalPartition::cartesian(rr, th, f0), SphericalPartition::cartesian(rr, th, f1)})
          sampled = std::min(sampled, (x - q).norm());
      }
    const double h = 2 * std::max({r1 * (t1 - t0), r1 * (f1 - f0), r1 - r0}) / kSamples;
    EXPECT_LE(d, sampled + 1e-12) << trial << ": " << d << " against " << sampled;
    EXPECT_GE(d, 0.98 * sampled / std::sqrt(3.0) - h) << trial << ": " << d << " against " << sampled;
  }
}

}  // namespace
}  // namespace hfc::formation
