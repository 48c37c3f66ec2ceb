#pragma once
// The polar partition of the 2-D control horizon (Section 4.3.1) and the
// multi-affine interpolation over its cells (Theorem 1, eq. 4.4-4.5).
//
// Cells R_{i,j}: ring i = 1..rings (i = 1 contains the desired position at the
// centre), sector j = 1..sectors counter-clockwise from theta = 0. Vertices of a
// cell are v_m, m = (m_theta m_r)_2 (eq. 4.3): v0 (r_i, th_j), v1 (r_i+1, th_j),
// v2 (r_i, th_j+1), v3 (r_i+1, th_j+1). In ring 1, v0 and v2 coincide at the
// origin (Remark 3) but keep their own theta.
//
// Header and source depend on Eigen only: the flight module uses them too.
#include <Eigen/Dense>
#include <array>
#include <string>

namespace hfc::formation {

/// How the spec's n_r, n_theta (, n_phi) count. Section 4.3.1 defines them as
/// numbers of partitioning curves (rings = n_r - 1); the thesis's simulations and
/// flight tests use them as numbers of cells: only that reading reproduces the
/// region labels stated for their initial points (Sections 4.6.4, 5.4; tested).
enum class CountConvention { Curves, Cells };
CountConvention parse_count_convention(const std::string& s);  ///< "curves" | "cells"; throws std::invalid_argument

struct CellIndex {
  int ring = 0, sector = 0;  ///< 1-based, as R_{i,j}
  bool operator==(const CellIndex&) const = default;
};

/// What the projection pi_Q maps a point to (Section 4.3.1).
enum class ElementKind { Cell, Detection, Vertex, Horizon, Outside };

struct Element {
  ElementKind kind = ElementKind::Outside;
  CellIndex cell;       ///< Cell: the cell; Detection: one side; Vertex: a cell touching it
  CellIndex neighbour;  ///< Detection: the other side (ring 0 never occurs: the centre is a vertex)
};

class PolarPartition {
 public:
  /// Preconditions (checked, std::invalid_argument naming the field): R_m > 0;
  /// at least 1 ring and 2 sectors once the convention is applied.
  PolarPartition(double R_m, int n_r, int n_theta, CountConvention convention);

  double horizon_radius() const { return R_m_; }
  int rings() const { return rings_; }
  int sectors() const { return sectors_; }
  int cell_count() const { return rings_ * sectors_; }
  double ring_width() const { return R_m_ / rings_; }
  double sector_width() const;  ///< rad
  double r(int i) const;        ///< r_i, i = 1..rings+1 (r_1 = 0)
  double theta(int j) const;    ///< theta_j, j = 1..sectors+1 (theta_1 = 0, last = 2 pi)

  /// Vertex v_m of a cell as a point (x, y); m = (m_theta m_r)_2.
  Eigen::Vector2d vertex(const CellIndex& c, int m) const;

  /// pi_Q: the element a point lies in; `tolerance` (m) is the width given to
  /// edges, vertices and the horizon so that a point within it counts as on them.
  Element locate(const Eigen::Vector2d& x, double tolerance = 1e-9) const;
  /// The cell whose closure contains x with (lambda_r, lambda_theta) in [0, 1];
  /// ring clamped to the horizon. Throws std::out_of_range beyond it.
  CellIndex cell_of(const Eigen::Vector2d& x) const;

  /// (lambda_r, lambda_theta) of x relative to cell c (Theorem 1); theta is
  /// unwrapped into the cell's sector, so the values may leave [0, 1] outside c.
  Eigen::Vector2d local_coordinates(const CellIndex& c, const Eigen::Vector2d& x) const;
  /// local_coordinates clamped to [0, 1]: where the flight module evaluates a
  /// cell's field for an estimate outside the cell (after a crossing, until it
  /// is confirmed), so the field there is a convex combination of the cell's
  /// vertex values, as inside (flight/formation_interface.cpp).
  Eigen::Vector2d local_coordinates_clamped(const CellIndex& c, const Eigen::Vector2d& x) const {
    return local_coordinates(c, x).cwiseMax(0.0).cwiseMin(1.0);
  }

  /// A lower bound of the distance from x to cell c (0 inside): the larger
  /// of the exact distances to the cell's ring and to its sector's wedge, two
  /// sets that contain the cell. Exact for a radial excess alone; otherwise
  /// at least about 1/sqrt(2) of the distance (tested against dense sampling).
  double distance_to_cell(const CellIndex& c, const Eigen::Vector2d& x) const;
  /// The neighbour across an edge, with theta wrapping; ring 0 or beyond the
  /// horizon returns ring = 0.
  CellIndex across(const CellIndex& c, int dr, int dtheta) const;

 private:
  double R_m_;
  int rings_, sectors_;
};

/// The distance from a point `excess` rad outside a convex wedge (an angle of
/// at most pi) and `radius` from its apex; 0 for excess <= 0.
double wedge_distance(double radius, double excess);

/// lambda_m of eq. (4.5) for m = 0..3.
std::array<double, 4> multi_affine_weights(double lambda_r, double lambda_theta);

/// u(x) = sum_m lambda_m u(v_m) (eq. 4.4) with the vertex values of cell c.
Eigen::Vector2d interpolate(const PolarPartition& p, const CellIndex& c,
                            const std::array<Eigen::Vector2d, 4>& vertex_values, const Eigen::Vector2d& x);
/// The field the flight module flies with cell c's values: interpolate at
/// local_coordinates_clamped (equal to interpolate inside c).
Eigen::Vector2d interpolate_flown(const PolarPartition& p, const CellIndex& c,
                                  const std::array<Eigen::Vector2d, 4>& vertex_values, const Eigen::Vector2d& x);

}  // namespace hfc::formation
