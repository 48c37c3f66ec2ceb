#pragma once
// A vehicle's clearance to a declared obstacle as a design-time bound
// (docs/des.md "Obstacles"). Over a time window the vehicle is within
// `reach_m` of a point that follows a nominal horizontal track, piecewise
// linear in time, plus a fixed offset; the obstacle is a vertical cylinder.
// The least clearance of that set is computed in closed form (point to
// segment per piece of the track, minus the reach and the radius) and again by
// sampling the window uniformly in time through an independent evaluation of
// the track; window_clearance refuses when the two disagree.
#include <Eigen/Dense>
#include <limits>
#include <vector>

namespace hfc::analysis {

/// On [t0_s, t1_s] the point p0_m + v_m_s (t - t0_s) (north, east; m). t1_s may be +inf (the last piece).
struct TrackPiece {
  double t0_s = 0, t1_s = 0;
  Eigen::Vector2d p0_m = Eigen::Vector2d::Zero(), v_m_s = Eigen::Vector2d::Zero();
};
/// Contiguous pieces in time order: each starts where (and when) the one before ends.
using NominalTrack = std::vector<TrackPiece>;

/// The track's point at time t (t within the track's span). Independent of the closed form's per-piece geometry.
Eigen::Vector2d track_at(const NominalTrack& track, double t);

struct ClearanceWindow {
  double from_s = 0, to_s = 0;  ///< to_s may be +inf
  Eigen::Vector2d offset_m = Eigen::Vector2d::Zero();
  double reach_m = 0;  ///< how far from track + offset the vehicle may be
};

struct DiscObstacle {
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double radius_m = 0;
};

struct WindowClearance {
  /// The least distance of the set to the cylinder's surface (negative: the set reaches inside), closed form.
  double closed_m = std::numeric_limits<double>::infinity();
  double t_s = std::numeric_limits<double>::quiet_NaN();  ///< when closed_m is attained
  /// The same from `samples` + 1 times spread evenly over the window (for an
  /// unbounded window, to past the closest approach of the last piece): at
  /// least closed_m, and at most resolution_m above it (the track moves at
  /// most the fastest piece's speed times half a sampling step).
  double sampled_m = std::numeric_limits<double>::infinity();
  double resolution_m = 0;
};

/// Preconditions (checked: std::invalid_argument naming the field): a
/// non-empty, contiguous track with finite positions and velocities and
/// t0_s < t1_s, starting at or before the window; window from_s finite and at
/// most to_s, reach_m finite and >= 0; radius_m finite and >= 0; samples >= 1.
/// Throws std::logic_error when the closed form and the sampling disagree.
WindowClearance window_clearance(const NominalTrack& track, const ClearanceWindow& window, const DiscObstacle& obstacle, int samples = 4000);

}  // namespace hfc::analysis
