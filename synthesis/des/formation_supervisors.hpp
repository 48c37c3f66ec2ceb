#pragma once
// The DES model of the polar-partitioned plant (alpha of Section 4.4.1) and the
// thesis's modular supervisors (Section 4.4.2): S_F reaches and keeps the
// formation (C_r^- outside ring 1, C0 in it), S_C answers the collision alarm C
// with C_theta^+ (turn to R_{i,j+1}) and then lets S_F resume.
//
// Names: regions "R(i,j)", detection elements "d(i,j>k,l)", events "C0", "Cr+",
// "Cr-", "Ctheta+", "Ctheta-" (controllable), "C" and "d(i,j>k,l)" (crossing
// detections, uncontrollable).
#include <string>
#include <vector>

#include "synthesis/des/automaton.hpp"
#include "synthesis/formation/polar_partition.hpp"

namespace hfc::des {

std::string region_name(const formation::CellIndex& c);
std::string detection_name(const formation::CellIndex& from, const formation::CellIndex& to);

/// G = (X, Sigma, alpha, X0, Xm): X0 = every region, Xm = ring 1.
Automaton formation_plant(const formation::PolarPartition& p);
/// S_F and S_C, every state marked; their initial states are named after the
/// plant's ("S_F:R(i,j)", "S_C:R(i,j)") for the coupling relation Upsilon.
Automaton reach_keep_supervisor(const formation::PolarPartition& p);
Automaton collision_supervisor(const formation::PolarPartition& p);

/// Upsilon: each plant region with the supervisor state of the same region.
std::vector<std::pair<int, int>> region_coupling(const Automaton& plant_like, const Automaton& supervisor,
                                                 const std::string& supervisor_prefix);

/// G || S_F || S_C with the couplings above.
Automaton formation_closed_loop(const formation::PolarPartition& p);

}  // namespace hfc::des
