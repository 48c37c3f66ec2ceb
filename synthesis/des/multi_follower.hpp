#pragma once
// N followers around one leader (issue 18): every follower flies the thesis's
// single-follower abstraction on its own partition, centred on its own desired
// position (offsets from synthesis/formation/formation_shape.hpp), and no two
// followers may come closer than a separation distance. Synthesised by Queiroz
// & Cury's local modular approach: one supervisor per follower,
// S_k = SupCon(G_k, K_k), and one per interacting pair,
// S_kl = SupCon(G_k || G_l, K_k || K_l || Safe_kl), whose nonconflict
// (analysis/des_verification.hpp, verify_nonconflict) makes their product the
// monolithic supervisor without building it.
//
// Names: follower k's events and states carry the prefix "f<k>:" (k = 1..N);
// each G_k starts in a state "start" from which the controllable
// "f<k>:start>R(i,j)" chooses the initial region (so every supervisor has one
// initial state and says, by the starts it keeps, from which regions it takes
// the follower). Safe_kl forbids every product state in which some cell the
// two followers may occupy (a region: its cell; a detection element: both
// cells; a keep element: all of ring 1) is closer than the separation plus
// both followers' position uncertainty (cell_separation.hpp's certified bound).
// Pairs whose horizons are that far apart need no supervisor: the model
// covers only followers inside their horizons, and there they are safe.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "synthesis/des/automaton.hpp"
#include "synthesis/des/formation_supervisors.hpp"
#include "synthesis/formation/polar_partition.hpp"

namespace hfc::des {

struct MultiFollowerProblem {
  formation::PolarPartition partition{10, 2, 4, formation::CountConvention::Cells};  ///< every follower's
  std::vector<Eigen::Vector2d> offsets;  ///< desired offsets from the leader (north, east; m), follower k at k - 1
  double separation_m = 3;               ///< no two followers closer (true positions)
  /// How far a follower's true position may lie outside the cell its
  /// supervisor state says (m): the estimation error, the detection band and
  /// the distance flown during the detection delay.
  double position_uncertainty_m = 0;
  double resolution_m = 0.5;  ///< covering resolution of the separation bound (m)
  /// The thesis's alarm memory per follower (K_C: the turn only after the
  /// leader alarm C); without it the turn is free, and a pair supervisor may
  /// use it to let one follower past another.
  bool alarm_memory = true;
  /// Symmetric: S_kl = SupCon(G_k || G_l, K_k || K_l || Safe_kl), Queiroz &
  /// Cury's local modular supervisors, whose product is the monolithic
  /// supervisor when they are nonconflicting (verified exactly, exponential in
  /// N). Priority: the follower with the lower index has way: S_kl =
  /// SupCon(S_k' || G_l, K_l || Safe_kl), where S_k' is follower k's own
  /// supervisor with its events treated as uncontrollable, so S_kl keeps l clear
  /// of whatever k may do and never restricts k; nonconflict then follows from
  /// local checks (analysis/des_verification.hpp, priority_nonconflict), linear
  /// in N, at the price of a smaller (still safe) closed-loop language.
  enum class Policy { Symmetric, Priority } policy = Policy::Symmetric;
};
/// Checks the problem (std::invalid_argument naming the field): at least one
/// offset, all finite; separation_m finite and > 0; position_uncertainty_m
/// finite and >= 0; resolution_m finite and > 0.
void validate(const MultiFollowerProblem& p);

/// G_k: the formation plant with a start state, events and states prefixed.
Automaton follower_plant(const CellGraph& g, const std::string& prefix);
/// K_k: the region rule (and, with alarm memory, K_C), with the same start.
Automaton follower_specification(const CellGraph& g, const std::string& prefix, bool alarm_memory);
std::string follower_prefix(int k);  ///< "f<k>:", k = 1..N

struct PairSupervisor {
  int k = 0, l = 0;  ///< followers, 1-based, k < l
  Automaton supervisor;
  int unsafe_cell_pairs = 0;  ///< cell pairs (of n x n) closer than the separation plus uncertainty
};
/// The pairs of initial regions (R_k, R_l) the pair supervisor takes its two
/// followers from (both starts, k's first), of n_cells^2.
int accepted_start_pairs(const PairSupervisor& p);

struct LocalModularSupervisors {
  std::vector<Automaton> follower;    ///< S_k, k = 1..N at k - 1
  std::vector<PairSupervisor> pairs;  ///< the interacting pairs
  /// Pairs (k < l) whose horizons are at least separation + 2 uncertainty apart.
  std::vector<std::pair<int, int>> apart;
  std::vector<Automaton> components() const;  ///< every S_k and S_kl
};
/// Throws std::invalid_argument naming the follower or pair whose supervisor
/// is empty (its desired slots too close for the separation, say).
LocalModularSupervisors local_modular_supervisors(const MultiFollowerProblem& p);
/// Every S_k, the interacting pairs named with no pair supervisor synthesised
/// (empty automata), and the pairs apart: what a formation flying its own
/// supervisors alone is judged with (analysis/des_verification.hpp,
/// own_supervisors_separate). Throws as local_modular_supervisors for S_k.
LocalModularSupervisors own_supervisors(const MultiFollowerProblem& p);

/// The cells (indices of cell_graph(p.partition)) follower k (1-based) may
/// occupy in each state of its own supervisor S_k (none in its start state).
std::vector<std::vector<int>> follower_occupancy(const MultiFollowerProblem& p, const Automaton& s_k, int k);
/// Safe_kl's complement on cells: unsafe[i * n + j] = 1 where cell i around
/// follower k's slot and cell j around follower l's are closer than the
/// separation plus both uncertainties (cell_separation.hpp's certified bound);
/// n = the partition's cell count, k and l 1-based.
std::vector<char> unsafe_cell_pairs(const MultiFollowerProblem& p, int k, int l);
/// The same for two followers whose slots are `shift` (= k's offset - l's)
/// apart, whichever slots they fly (a reconfiguration's followers out of
/// step), each cell pair decided on first use and remembered: the out-of-step
/// verdict judges hundreds of shifts, each on the few cells two followers
/// reach. Not thread-safe.
class UnsafeCellPairsOnDemand {
 public:
  UnsafeCellPairsOnDemand(const MultiFollowerProblem& p, const Eigen::Vector2d& shift);  ///< std::invalid_argument: p invalid or shift not finite
  bool operator()(int i, int j);  ///< cell indices of cell_graph(p.partition)
 private:
  const MultiFollowerProblem* p_;
  Eigen::Vector2d shift_;
  std::vector<signed char> known_;  ///< -1 not yet decided, else 0 / 1
};
/// Whether two followers whose slots are `shift` apart are too far apart to
/// interact: their horizons at least separation + 2 uncertainty apart (the
/// test that puts a pair among LocalModularSupervisors::apart).
bool horizons_apart_for_shift(const MultiFollowerProblem& p, const Eigen::Vector2d& shift);
/// Safe_kl as a sub-automaton of G_k || G_l (the symmetric policy's
/// specification; k, l 1-based, k != l).
Automaton pair_safety_specification(const MultiFollowerProblem& p, int k, int l);
/// S_k started in any of `starts` only: its other start events removed,
/// trimmed to the states then reachable (the start state alone if S_k takes
/// the follower from none of them).
Automaton started_in(const Automaton& s_k, int k, const std::vector<formation::CellIndex>& starts);

/// SupCon(G_1 || ... || G_N, K_1 || ... || K_N || every Safe_kl): the
/// monolithic supervisor, exponential in N, for comparison on small cases.
Automaton monolithic_supervisor(const MultiFollowerProblem& p);

}  // namespace hfc::des
