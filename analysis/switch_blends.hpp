#pragma once
// Theorem 9's switch blends judged against the abstraction they must keep.
//
// When the supervisor switches the field (a new cell's command, or a new label
// in the same cell), the flight module does not jump to the new vertex values:
// each vertex the new cell shares with the previous field starts from what that
// field showed there and turns to the new entry's value over Delta t (shortest
// arc, magnitude linear; flight/formation_interface.cpp). The thesis's proof
// says the blended values "satisfy the conditions of Corollary 2 for the whole
// transition time": the facets the new entry blocks stay blocked while the
// field turns, so the bisimulation of Theorem 4 holds through a switch.
//
// What is judged: every switch the supervisor can make in the flight order (on
// entering a region the alarm is stepped before the region's command is set, so
// an alarm switches from the previous cell's field straight to the turn), and at
// every vertex it shares with the previous field, every blocked-facet condition
// of the new entry whose crossing the supervisor would not expect next (a
// crossing it expects, e.g. any ring-1 crossing under C0 through the keep
// elements, is in the model). Exit conditions are not judged: a blend delays
// the exit (liveness), it does not leave the model.
//
// Two computations:
//  A (the argument): the conditions are open half-spaces through the origin
//    (3-D: intersections of them over a facet's normals, still a convex cone),
//    and every point of a shortest arc between two vectors less than pi apart
//    is a non-negative combination of them, so a blend stays inside exactly
//    when its ends do. Switches are at least tau_d apart (flight rule: a
//    crossing is confirmed tau_d after the estimate entered the cell), so with
//    Delta t <= tau_d every blend is over before the next switch and starts
//    from the previous entry's own values: A judges those. With Delta t > tau_d
//    a blend may be interrupted, a vertex may show any value in the cone of the
//    values, at that point, of the fields that can precede there, and A judges
//    that whole backward closure (timing ignored: sound, not tight).
//  B (sampling): the blends themselves (with Delta t > tau_d two switches deep,
//    the previous blend interrupted at s1 in [tau_d / Delta t, 1)), on a grid,
//    with a slerp written apart from the flight module's rotation, judged on
//    the same conditions.
// The flight module keeps a blend only where its start is inside (it checks
// the start it has, formation_interface.hpp); A counts the starts it may cut,
// i.e. where Theorem 9's continuity is given up to keep the abstraction. B
// samples the kept blends: a sampled point outside would mean the argument the
// flight module relies on is wrong, and the check refuses.
// The conditions are Corollary 2's sufficient ones (on an arc edge both end
// normals at each vertex): a cut start is one the argument cannot keep, not
// necessarily one that would have crossed. Measured on the shipped tables
// (docs/formation.md "Switch blends"): with Delta t <= tau_d no 2-D start is
// cut, while the 3-D partition's polar axis, where every sector of a cone
// meets, cuts the turn-then-approach starts there.
#include <limits>
#include <string>

#include "synthesis/des/decision_table.hpp"
#include "synthesis/des/formation_supervisors.hpp"
#include "synthesis/formation/vertex_optimiser.hpp"

namespace hfc::formation {

struct SwitchBlendCheck {
  int switches = 0;       ///< distinct (previous field, supervisor state) switches in the flight order
  int shared_starts = 0;  ///< (switch, vertex) pairs whose blend starts from the previous field's value
  int missing = 0;        ///< switches into a cell/label with no feasible entry
  std::string first_missing;
  bool blends_complete = false;  ///< Delta t <= tau_d: A judged the previous entries' own values
  int judged = 0;                ///< (start value, condition) pairs computation A judged
  /// Shared-vertex starts with a value outside a required condition: the flight module takes the new value there
  /// (continuity given up, the abstraction kept). With Delta t > tau_d an upper bound (the closure).
  int starts_cut = 0;
  std::string first_cut;  ///< names the switch, vertex, condition and value
  double smallest_slack = std::numeric_limits<double>::infinity();  ///< min of -c'u / v_max over the values inside
  int sampled = 0, sampled_violations = 0;  ///< B: points on the kept blends, and those outside a required condition
  std::string first_sampled_violation;
  /// The rate a kept blend changes its vertex value at (m/s^2), the switch's term beside the in-cell
  /// acceleration: A's bound over every kept start (only with Delta t <= tau_d, where the starts are
  /// exact; 0 otherwise) and B's largest chord over its samples, which may not exceed it.
  double largest_blend_rate_m_s2 = 0, sampled_blend_rate_m_s2 = 0;
  bool rates_agree() const { return !blends_complete || sampled_blend_rate_m_s2 <= largest_blend_rate_m_s2 * (1 + 1e-9) + 1e-12; }
  /// Every kept blend stays inside (A's argument, and B found nothing against it), every switch has an entry,
  /// and there was something to judge.
  bool certified() const { return switches > 0 && missing == 0 && sampled_violations == 0 && rates_agree(); }
  /// Theorem 9's continuity too: no start is cut.
  bool continuous() const { return certified() && starts_cut == 0; }
};

/// The closed-loop supervisor's decision table (state names "R(..)|..." for
/// region states), its cell graph, the vertex table it commands, the detection
/// delay tau_d and the transition time Delta t (s). A commanded cell/label
/// without a feasible entry counts as a violation. Throws
/// std::invalid_argument naming the argument if tau_d or Delta t is not
/// positive or samples_per_blend < 1, or if the graph and the partition
/// disagree (a region the partition does not have).
SwitchBlendCheck check_switch_blends(const des::DecisionTable& supervisor, const des::CellGraph& cells, const VertexTable& table,
                                     double tau_d_s, double smoothing_s, int samples_per_blend = 16);
SwitchBlendCheck check_switch_blends(const des::DecisionTable& supervisor, const des::CellGraph& cells, const VertexTable3& table,
                                     double tau_d_s, double smoothing_s, int samples_per_blend = 8);

/// B's arc, independent of the flight module's: the direction turns at a
/// constant rate in the plane of a and b, the magnitude linearly; linear when
/// either end is 0; opposite directions turn within the horizontal plane when
/// a has a horizontal part.
Eigen::Vector3d slerp_blend(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s);

}  // namespace hfc::formation
