#pragma once
// Reconfiguration between two shapes (issue 18): which follower takes which
// new slot, and the slot moves in steps small enough for the abstraction.
//
// A follower's partition moves with its slot; the thesis's abstraction covers a
// follower inside the partition's horizon only, so a move of tens of metres is
// flown as `steps` equal moves of at most step_max_m, every follower stepping
// at once (each step a Formation task with the next offset, docs/des.md
// "Reconfiguration"). The assignment is the permutation that keeps every two
// followers' straight paths (old slot to new) and every path and the leader
// at least `clearance_m` apart, as sets: whatever the followers' relative
// timing, two followers on their paths are never closer. Among those it
// minimises the longest path, then the total: a branch and bound over the N!
// permutations, in the order an exhaustive search visits them and leaving a
// branch only where no completion could be taken, so the assignment is the
// exhaustive search's (tested against it), optimal, not heuristic. It
// refuses rather than searches past 2 x 10^8 partial assignments.
//
// What this does not prove: that the followers stay on their paths. Each
// flies its cell controllers towards its new slot, within the position
// uncertainty the clearance is sized with only where the paths are straight
// enough. What proves the plan is `hfc-design reconfigure`'s certificate of
// every step (the followers' own supervisors keep every pair apart from each
// step's start sets, in step and out of step; design/reconfiguration_design.hpp,
// docs/des.md "Reconfiguration").
//
// Header and source depend on Eigen only.
#include <Eigen/Dense>
#include <vector>

namespace hfc::formation {

struct ReconfigurationPlan {
  std::vector<int> slot_of;  ///< follower k (0-based) takes new slot slot_of[k]
  int steps = 0;             ///< equal moves, every follower at once
  /// offsets[s][k]: follower k's slot after step s + 1 (north, east; m); the last is its new slot.
  std::vector<std::vector<Eigen::Vector2d>> offsets;
  double longest_path_m = 0, total_path_m = 0;
  /// The least distance between two followers' paths (segments), and between
  /// a path and the leader (the origin); each pair (k, l) 0-based, l = -1 the leader.
  double least_pair_distance_m = 0, least_leader_distance_m = 0;
  int closest_k = -1, closest_l = -1;
};

/// The least distance between segments [a0, a1] and [b0, b1] (closed form:
/// the minimum of a convex quadratic over the unit square, on its boundary
/// unless the segments cross).
double segment_distance(const Eigen::Vector2d& a0, const Eigen::Vector2d& a1, const Eigen::Vector2d& b0, const Eigen::Vector2d& b1);
/// The least distance from point p to segment [a0, a1].
double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a0, const Eigen::Vector2d& a1);

/// The most followers a reconfiguration assigns (a scenario flies at most 16 vehicles).
inline constexpr std::size_t kMaxReconfigurationFollowers = 15;

/// Plans the reconfiguration from slots `from` to slots `to` (the same count,
/// 1..kMaxReconfigurationFollowers, all finite). Throws std::invalid_argument naming the argument when
/// the sizes differ or are out of range, step_max_m or clearance_m is not
/// finite and positive, or no assignment keeps the clearance (the message
/// names the best assignment's closest pair and its distance).
ReconfigurationPlan plan_reconfiguration(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to,
                                         double step_max_m, double clearance_m);

}  // namespace hfc::formation
