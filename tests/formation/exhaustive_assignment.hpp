#pragma once
// The exhaustive slot assignment, the reference the branch and bound of
// synthesis/formation/reconfiguration.cpp is held to (tests) and timed against
// (benchmarks): every permutation, in std::next_permutation order.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "synthesis/formation/reconfiguration.hpp"

namespace hfc::formation {

// Every permutation in std::next_permutation order: the first clear one with the least longest
// path, then the least total (the same tolerances), and without a clear one
// the first whose least distance is largest (`clear` false, and
// `nearest_least` that distance).
struct Exhaustive {
  std::vector<int> slot_of;
  bool clear = false;
  double nearest_least = -1;
};
inline Exhaustive exhaustive_assignment(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to, double clearance) {
  const std::size_t n = from.size();
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  Exhaustive e;
  double best_longest = 0, best_total = 0;
  std::vector<int> nearest;
  do {
    double longest = 0, total = 0, least = INFINITY;
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d& end = to[static_cast<std::size_t>(perm[k])];
      longest = std::max(longest, (end - from[k]).norm());
      total += (end - from[k]).norm();
      least = std::min(least, point_segment_distance(Eigen::Vector2d::Zero(), from[k], end));
      for (std::size_t l = k + 1; l < n; ++l) least = std::min(least, segment_distance(from[k], end, from[l], to[static_cast<std::size_t>(perm[l])]));
    }
    if (least > e.nearest_least) e.nearest_least = least, nearest = perm;
    if (least < clearance) continue;
    if (!e.clear || longest < best_longest - 1e-9 || (longest <= best_longest + 1e-9 && total < best_total - 1e-9))
      e.slot_of = perm, best_longest = longest, best_total = total, e.clear = true;
  } while (std::next_permutation(perm.begin(), perm.end()));
  if (!e.clear) e.slot_of = nearest;
  return e;
}

}  // namespace hfc::formation
