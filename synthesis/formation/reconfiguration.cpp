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

namespace {

// The geometry of every follower-slot choice, computed once: the search reads it n! times at worst.
struct AssignmentGeometry {
  std::size_t n = 0;
  std::vector<double> length, leader;  // [k * n + s]: follower k to slot s: its path's length, its distance to the leader
  std::vector<double> pair;            // [((k * n + s) * n + l) * n + t], k < l: the two paths' distance
  double pair_distance(std::size_t k, std::size_t s, std::size_t l, std::size_t t) const { return pair[((k * n + s) * n + l) * n + t]; }
};

AssignmentGeometry assignment_geometry(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to) {
  AssignmentGeometry g;
  const std::size_t n = g.n = from.size();
  g.length.resize(n * n), g.leader.resize(n * n), g.pair.assign(n * n * n * n, INFINITY);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t s = 0; s < n; ++s) {
      g.length[k * n + s] = (to[s] - from[k]).norm();
      g.leader[k * n + s] = point_segment_distance(Eigen::Vector2d::Zero(), from[k], to[s]);
      for (std::size_t l = k + 1; l < n; ++l)
        for (std::size_t t = 0; t < n; ++t)
          if (t != s) g.pair[((k * n + s) * n + l) * n + t] = segment_distance(from[k], to[s], from[l], to[t]);
    }
  return g;
}

// A complete assignment's figures, in the order the plan reports them (the closest pair: the first least in
// follower order, the leader before the followers after k).
ReconfigurationPlan evaluate(const AssignmentGeometry& g, const std::vector<int>& perm, double& least) {
  ReconfigurationPlan p;
  p.least_pair_distance_m = p.least_leader_distance_m = least = INFINITY;
  const std::size_t n = g.n;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t s = static_cast<std::size_t>(perm[k]);
    p.longest_path_m = std::max(p.longest_path_m, g.length[k * n + s]);
    p.total_path_m += g.length[k * n + s];
    const double dl = g.leader[k * n + s];
    p.least_leader_distance_m = std::min(p.least_leader_distance_m, dl);
    if (dl < least) least = dl, p.closest_k = static_cast<int>(k), p.closest_l = -1;
    for (std::size_t l = k + 1; l < n; ++l) {
      const double d = g.pair_distance(k, s, l, static_cast<std::size_t>(perm[l]));
      p.least_pair_distance_m = std::min(p.least_pair_distance_m, d);
      if (d < least) least = d, p.closest_k = static_cast<int>(k), p.closest_l = static_cast<int>(l);
    }
  }
  p.slot_of = perm;
  return p;
}

// Depth-first over the permutations in lexicographic order (follower k takes the free slots in increasing
// order), as std::next_permutation visits them, so that ties resolve to the same assignment as an exhaustive
// search; a subtree is left only where no completion could be taken (tests/formation/test_reconfiguration.cpp
// checks it against the exhaustive search on random instances). Two searches share it:
//  - Clear: every path and pair at least `clearance` apart; the least longest path, then the least total
//    (a completion's longest is at least the partial one and each remaining follower's shortest free path, its
//    total at least the partial one plus each remaining follower's shortest free path).
//  - Nearest (for the refusal, when none is clear): the assignment whose least distance is largest; a partial
//    least at most the best one found cannot become larger.
// The pruning compares with the best found so far under take()'s 1e-9 tolerances, as the exhaustive search
// compares each permutation; only near-ties that straddle 1e-9 (lengths equal to within a nanometre, yet not
// to within rounding) could resolve differently from the exhaustive order. Symmetric shapes tie to within
// rounding, which it handles (the property test's shape pairs).
class AssignmentSearch {
 public:
  enum class Goal { Clear, Nearest };
  AssignmentSearch(const AssignmentGeometry& g, Goal goal, double clearance) : g_(g), goal_(goal), clearance_(clearance), perm_(g.n), used_(g.n, false) {}

  bool run() {
    descend(0, 0, 0, INFINITY);
    return found_;
  }
  const std::vector<int>& best() const { return best_perm_; }

 private:
  void descend(std::size_t k, double longest, double total, double least) {
    if (++nodes_ > kNodeBudget)
      throw std::invalid_argument("reconfiguration: the assignment search passed " + std::to_string(kNodeBudget) + " partial assignments of " +
                                  std::to_string(g_.n) + " followers: refused rather than searched without end");
    const std::size_t n = g_.n;
    if (k == n) return take(longest, total, least);
    if (found_ && goal_ == Goal::Clear) {
      double longest_lb = longest, total_lb = total;
      for (std::size_t j = k; j < n; ++j) {
        double shortest = INFINITY;
        for (std::size_t s = 0; s < n; ++s)
          if (!used_[s]) shortest = std::min(shortest, g_.length[j * n + s]);
        longest_lb = std::max(longest_lb, shortest), total_lb += shortest;
      }
      // take() would replace the best only if longest < best - 1e-9, or longest <= best + 1e-9 and total < best - 1e-9.
      if (longest_lb > best_longest_ + 1e-9) return;
      if (!(longest_lb < best_longest_ - 1e-9) && !(total_lb < best_total_ - 1e-9)) return;
    }
    for (std::size_t s = 0; s < n; ++s) {
      if (used_[s]) continue;
      double l = std::min(least, g_.leader[k * n + s]);
      for (std::size_t j = 0; j < k; ++j) l = std::min(l, g_.pair_distance(j, static_cast<std::size_t>(perm_[j]), k, s));
      if (goal_ == Goal::Clear && l < clearance_) continue;
      if (goal_ == Goal::Nearest && !(l > best_least_)) continue;
      perm_[k] = static_cast<int>(s), used_[s] = true;
      descend(k + 1, std::max(longest, g_.length[k * n + s]), total + g_.length[k * n + s], l);
      used_[s] = false;
    }
  }
  void take(double longest, double total, double least) {
    if (goal_ == Goal::Nearest) {
      if (least > best_least_) best_least_ = least, best_perm_ = perm_, found_ = true;
      return;
    }
    if (!found_ || longest < best_longest_ - 1e-9 || (longest <= best_longest_ + 1e-9 && total < best_total_ - 1e-9))
      best_longest_ = longest, best_total_ = total, best_perm_ = perm_, found_ = true;
  }

  static constexpr long long kNodeBudget = 200'000'000;
  const AssignmentGeometry& g_;
  Goal goal_;
  double clearance_;
  std::vector<int> perm_, best_perm_;
  std::vector<bool> used_;
  bool found_ = false;
  double best_longest_ = INFINITY, best_total_ = INFINITY, best_least_ = -1;
  long long nodes_ = 0;
};

}  // namespace

ReconfigurationPlan plan_reconfiguration(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to,
                                         double step_max_m, double clearance_m) {
  const std::size_t n = from.size();
  if (n < 1 || n > kMaxReconfigurationFollowers)
    throw std::invalid_argument("reconfiguration: from: 1 to " + std::to_string(kMaxReconfigurationFollowers) + " followers, got " + std::to_string(n));
  if (to.size() != n)
    throw std::invalid_argument("reconfiguration: to: " + std::to_string(to.size()) + " slots for " + std::to_string(n) + " followers");
  for (std::size_t k = 0; k < n; ++k) {
    if (!from[k].allFinite()) throw std::invalid_argument("reconfiguration: from[" + std::to_string(k) + "]: not finite");
    if (!to[k].allFinite()) throw std::invalid_argument("reconfiguration: to[" + std::to_string(k) + "]: not finite");
  }
  if (!std::isfinite(step_max_m) || !(step_max_m > 0)) throw std::invalid_argument("reconfiguration: step_max_m must be finite and > 0 (m)");
  if (!std::isfinite(clearance_m) || !(clearance_m > 0)) throw std::invalid_argument("reconfiguration: clearance_m must be finite and > 0 (m)");

  const AssignmentGeometry g = assignment_geometry(from, to);
  AssignmentSearch clear(g, AssignmentSearch::Goal::Clear, clearance_m);
  if (!clear.run()) {
    AssignmentSearch nearest_search(g, AssignmentSearch::Goal::Nearest, clearance_m);
    nearest_search.run();
    double least = 0;
    const ReconfigurationPlan nearest = evaluate(g, nearest_search.best(), least);
    const std::string who = "follower " + std::to_string(nearest.closest_k + 1) +
                            (nearest.closest_l < 0 ? std::string(" and the leader") : " and follower " + std::to_string(nearest.closest_l + 1));
    throw std::invalid_argument("reconfiguration: no assignment keeps the paths " + std::to_string(clearance_m) +
                                " m apart: the best comes " + std::to_string(least) + " m close (" + who + ")");
  }
  double least = 0;
  ReconfigurationPlan best = evaluate(g, clear.best(), least);
  if (least < clearance_m) throw std::logic_error("reconfiguration: internal: the search's assignment is not clear");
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
