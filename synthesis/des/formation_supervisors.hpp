#pragma once
// The DES model of the partitioned plant (alpha of Sections 4.4.1 and 4.6.2)
// and the thesis's modular supervisors (Sections 4.4.2, 4.6.3): S_F reaches and
// keeps the formation (C_r^- outside ring 1, C0 in it), S_C answers the
// collision alarm C with C_theta^+ (turn to the next sector) and then lets S_F
// resume. Built for any polar (2-D) or spherical (3-D) partition.
//
// Names: regions "R(i,j)" / "R(i,j,k)", detection elements "d(<from>><to>)",
// events "C0", "Cr+", "Cr-", "Ctheta+", "Ctheta-", "Cphi+", "Cphi-"
// (controllable), "C" and the detections (uncontrollable).
#include <string>
#include <vector>

#include "synthesis/des/automaton.hpp"
#include "synthesis/formation/polar_partition.hpp"
#include "synthesis/formation/spherical_partition.hpp"

namespace hfc::des {

/// The partition as the DES sees it: cells, their ring, and for each cell the
/// commands the plant allows with the neighbour each leads to.
struct CellGraph {
  struct Move {
    std::string label;
    int to;
  };
  std::vector<std::string> names;  ///< "R(i,j)" or "R(i,j,k)"
  std::vector<int> ring;
  std::vector<std::vector<Move>> moves;
  std::vector<std::string> labels;  ///< every command label of this dimension
};
CellGraph cell_graph(const formation::PolarPartition& p);
CellGraph cell_graph(const formation::SphericalPartition& p);

std::string region_name(const formation::CellIndex& c);
std::string region_name(const formation::SphericalCellIndex& c);
std::string detection_name(const std::string& from_region, const std::string& to_region);
std::string detection_name(const formation::CellIndex& from, const formation::CellIndex& to);

/// Every detection event of the model with its cells' indices: d(from>to)
/// for the crossings of the plant's moves, then d(*>1,j) (from = -1) for the
/// keep elements' crossings into R(1,j) from any other ring-1 cell.
struct DetectionEvent {
  std::string name;
  int from, to;
};
std::vector<DetectionEvent> detection_events(const CellGraph& g);
/// "d(*>1,j)" for "R(1,j)".
std::string keep_entry_name(const std::string& region);

/// G = (X, Sigma, alpha, X0, Xm): X0 = every region, Xm = ring 1 and its keep
/// elements. In ring 1, C0 leads to the region's keep element "keep(1,j)",
/// from which the estimate may be confirmed in any other ring-1 cell
/// (d(*>1,j')): C0 holds the estimate, not the truth, and the centre vertex,
/// shared by every ring-1 cell, gives C0 no margin against the estimate's
/// drift (docs/des.md, "Keeping the formation under estimation error").
Automaton formation_plant(const CellGraph& g);
/// "keep(1,j)" for "R(1,j)".
std::string keep_element_name(const std::string& region);
/// S_F and S_C, every state marked; their region states are named
/// "S_F:R(..)" / "S_C:R(..)" for the coupling relation Upsilon.
Automaton reach_keep_supervisor(const CellGraph& g);
Automaton collision_supervisor(const CellGraph& g);

/// Upsilon: each initial state of `g` (named "R(..)" or "R(..)|...") with the
/// supervisor state `prefix` + that region.
std::vector<std::pair<int, int>> region_coupling(const Automaton& g, const Automaton& supervisor,
                                                 const std::string& prefix);

/// G || S_F || S_C with the couplings above.
Automaton formation_closed_loop(const CellGraph& g);

/// The same specifications written declaratively, for SupCon: a rule on the
/// plant's regions (ring 1: only C0; elsewhere only C_r^- and the turn) as a
/// copy of G without the commands it forbids, and a two-state memory of the
/// alarm (after C only the turn, and the turn only after C).
Automaton region_rule_specification(const CellGraph& g);
Automaton alarm_memory_specification(const CellGraph& g);
/// SupCon(G, region rule || alarm memory): should generate and mark the same
/// language as the hand-built G || S_F || S_C (tested).
Automaton formation_supcon(const CellGraph& g);

template <class Partition>
Automaton formation_plant(const Partition& p) { return formation_plant(cell_graph(p)); }
template <class Partition>
Automaton reach_keep_supervisor(const Partition& p) { return reach_keep_supervisor(cell_graph(p)); }
template <class Partition>
Automaton collision_supervisor(const Partition& p) { return collision_supervisor(cell_graph(p)); }
template <class Partition>
Automaton formation_closed_loop(const Partition& p) { return formation_closed_loop(cell_graph(p)); }

}  // namespace hfc::des
