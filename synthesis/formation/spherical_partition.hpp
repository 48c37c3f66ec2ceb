#pragma once
// The spherical partition of the 3-D control horizon (Section 4.6.1) and the
// multi-affine weights of Theorem 5 (eq. 4.16-4.17). Points are relative
// positions in the thesis's NED frame (Section 2.3): theta = atan2(y, x), and
// phi is the polar angle from the upward vertical, phi = acos(-z / r); with it
// the thesis's stated labels are reproduced (tests/formation).
//
// Eigen only: the flight module uses it too.
#include <Eigen/Dense>
#include <array>

#include "synthesis/formation/polar_partition.hpp"

namespace hfc::formation {

struct SphericalCellIndex {
  int ring = 0, sector = 0, cone = 0;  ///< 1-based, as R_{i,j,k}
  bool operator==(const SphericalCellIndex&) const = default;
};

class SphericalPartition {
 public:
  /// Preconditions (std::invalid_argument naming the field): R_m > 0; at least 1
  /// ring, 2 sectors and 2 cones once the convention is applied.
  SphericalPartition(double R_m, int n_r, int n_theta, int n_phi, CountConvention convention);

  double horizon_radius() const { return R_m_; }
  int rings() const { return rings_; }
  int sectors() const { return sectors_; }
  int cones() const { return cones_; }
  int cell_count() const { return rings_ * sectors_ * cones_; }
  double r(int i) const;      ///< r_i, i = 1..rings+1
  double theta(int j) const;  ///< theta_j, j = 1..sectors+1
  double phi(int k) const;    ///< phi_k, k = 1..cones+1 (phi_1 = 0 up, last = pi down)

  /// (r, theta, phi) of a NED point.
  static Eigen::Vector3d spherical(const Eigen::Vector3d& x);
  /// The NED point of (r, theta, phi).
  static Eigen::Vector3d cartesian(double r, double theta, double phi);

  /// The cell whose closure contains x; throws std::out_of_range beyond the horizon.
  SphericalCellIndex cell_of(const Eigen::Vector3d& x) const;
  /// Vertex v_m, m = (m_phi m_theta m_r)_2.
  Eigen::Vector3d vertex(const SphericalCellIndex& c, int m) const;
  /// A lower bound of the distance from x to cell c (0 inside): the largest of
  /// the exact distances to the cell's shell, its sector's wedge and its
  /// cones' band, three sets that contain the cell (as
  /// PolarPartition::distance_to_cell; at a corner at least 1/sqrt(3) of it).
  double distance_to_cell(const SphericalCellIndex& c, const Eigen::Vector3d& x) const;
  /// (lambda_r, lambda_theta, lambda_phi) of x relative to cell c.
  Eigen::Vector3d local_coordinates(const SphericalCellIndex& c, const Eigen::Vector3d& x) const;
  /// local_coordinates clamped to [0, 1], as PolarPartition::local_coordinates_clamped.
  Eigen::Vector3d local_coordinates_clamped(const SphericalCellIndex& c, const Eigen::Vector3d& x) const {
    return local_coordinates(c, x).cwiseMax(0.0).cwiseMin(1.0);
  }

 private:
  double R_m_;
  int rings_, sectors_, cones_;
};

/// lambda_m of eq. (4.17), m = (m_phi m_theta m_r)_2 = 0..7.
std::array<double, 8> multi_affine_weights_3d(double lambda_r, double lambda_theta, double lambda_phi);

/// u(x) = sum_m lambda_m u(v_m) (eq. 4.16) with the vertex values of cell c.
Eigen::Vector3d interpolate(const SphericalPartition& p, const SphericalCellIndex& c,
                            const std::array<Eigen::Vector3d, 8>& vertex_values, const Eigen::Vector3d& x);
/// The field the flight module flies with cell c's values: interpolate at
/// local_coordinates_clamped (equal to interpolate inside c).
Eigen::Vector3d interpolate_flown(const SphericalPartition& p, const SphericalCellIndex& c,
                                  const std::array<Eigen::Vector3d, 8>& vertex_values, const Eigen::Vector3d& x);

}  // namespace hfc::formation
