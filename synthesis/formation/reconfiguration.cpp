#include "synthesis/formation/reconfiguration.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace hfc::formation {

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a0, const Eigen::Vector2d& a1) {
  const Eigen::Vector2d d = a1 - a0;
  const double len2 = d.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a0).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a0 + s * d - p).norm();
}

double segment_distance(const Eigen::Vector2d& a0, const Eigen::Vector2d& a1, const Eigen::Vector2d& b0, const Eigen::Vector2d& b1) {
  // Crossing segments (proper or touching) are 0 apart: the orientations of each one's ends about the other differ.
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double o1 = cross(a1 - a0, b0 - a0), o2 = cross(a1 - a0, b1 - a0), o3 = cross(b1 - b0, a0 - b0), o4 = cross(b1 - b0, a1 - b0);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return 0;
  // Otherwise the minimum over the unit square lies on its boundary: an end of one segment against the other.
  return std::min({point_segment_distance(a0, b0, b1), point_segment_distance(a1, b0, b1), point_segment_distance(b0, a0, a1),
                   point_segment_distance(b1, a0, a1)});
}

ReconfigurationPlan plan_reconfiguration(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to,
                                         double step_max_m, double clearance_m) {
  const std::size_t n = from.size();
  if (n < 1 || n > 8) throw std::invalid_argument("reconfiguration: from: 1 to 8 followers (the assignment is exhaustive), got " + std::to_string(n));
  if (to.size() != n)
    throw std::invalid_argument("reconfiguration: to: " + std::to_string(to.size()) + " slots for " + std::to_string(n) + " followers");
  for (std::size_t k = 0; k < n; ++k) {
    if (!from[k].allFinite()) throw std::invalid_argument("reconfiguration: from[" + std::to_string(k) + "]: not finite");
    if (!to[k].allFinite()) throw std::invalid_argument("reconfiguration: to[" + std::to_string(k) + "]: not finite");
  }
  if (!std::isfinite(step_max_m) || !(step_max_m > 0)) throw std::invalid_argument("reconfiguration: step_max_m must be finite and > 0 (m)");
  if (!std::isfinite(clearance_m) || !(clearance_m > 0)) throw std::invalid_argument("reconfiguration: clearance_m must be finite and > 0 (m)");

  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  ReconfigurationPlan best, nearest;  // the best clear assignment; the one whose closest pair is farthest (for the refusal)
  bool found = false;
  double nearest_least = -1;
  do {
    ReconfigurationPlan p;
    p.least_pair_distance_m = p.least_leader_distance_m = INFINITY;
    double least = INFINITY;
    for (std::size_t k = 0; k < n; ++k) {
      const double len = (to[static_cast<std::size_t>(perm[k])] - from[k]).norm();
      p.longest_path_m = std::max(p.longest_path_m, len);
      p.total_path_m += len;
      const double dl = point_segment_distance(Eigen::Vector2d::Zero(), from[k], to[static_cast<std::size_t>(perm[k])]);
      if (dl < p.least_leader_distance_m) p.least_leader_distance_m = dl;
      if (dl < least) least = dl, p.closest_k = static_cast<int>(k), p.closest_l = -1;
      for (std::size_t l = k + 1; l < n; ++l) {
        const double d = segment_distance(from[k], to[static_cast<std::size_t>(perm[k])], from[l], to[static_cast<std::size_t>(perm[l])]);
        if (d < p.least_pair_distance_m) p.least_pair_distance_m = d;
        if (d < least) least = d, p.closest_k = static_cast<int>(k), p.closest_l = static_cast<int>(l);
      }
    }
    p.slot_of = perm;
    if (least > nearest_least) nearest_least = least, nearest = p;
    if (least < clearance_m) continue;
    // Longest path first, then the total; ties keep the first permutation (lexicographic order: deterministic).
    if (!found || p.longest_path_m < best.longest_path_m - 1e-9 ||
        (p.longest_path_m <= best.longest_path_m + 1e-9 && p.total_path_m < best.total_path_m - 1e-9))
      best = p, found = true;
  } while (std::next_permutation(perm.begin(), perm.end()));
  if (!found) {
    const std::string who = "follower " + std::to_string(nearest.closest_k + 1) +
                            (nearest.closest_l < 0 ? std::string(" and the leader") : " and follower " + std::to_string(nearest.closest_l + 1));
    throw std::invalid_argument("reconfiguration: no assignment keeps the paths " + std::to_string(clearance_m) +
                                " m apart: the best comes " + std::to_string(nearest_least) + " m close (" + who + ")");
  }
  best.steps = std::max(1, static_cast<int>(std::ceil(best.longest_path_m / step_max_m - 1e-9)));
  best.offsets.assign(static_cast<std::size_t>(best.steps), std::vector<Eigen::Vector2d>(n));
  for (int s = 1; s <= best.steps; ++s)
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d& a = from[k];
      const Eigen::Vector2d& b = to[static_cast<std::size_t>(best.slot_of[k])];
      // The last step lands exactly on the new slot (no rounding left in the final offset).
      best.offsets[static_cast<std::size_t>(s - 1)][k] = s == best.steps ? b : Eigen::Vector2d(a + (b - a) * (static_cast<double>(s) / best.steps));
    }
  return best;
}

}  // namespace hfc::formation
