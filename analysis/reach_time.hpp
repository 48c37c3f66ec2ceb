#pragma once
// How long the abstraction (2-D, and 3-D: Theorems 6-7) may take to bring a
// follower into ring 1: an upper bound from every start, for the runs the
// abstraction describes (every crossing one the supervisor expects, the
// estimate the truth, the velocity the command; relative to the leader, whose
// velocity the field adds to).
//
// 3-D in brief: the same argument over the spherical cell (eq. 4.16: the
// field a convex combination of its eight vertex values), directions spread
// on the sphere, the extent of a spherical block exact (corners, the edges'
// stationary points, n = +-d inside). Near the polar axis the detector's
// distance to a sector's wedge, r sin(phi) sin(excess), vanishes: a sector
// crossing of a cell touching the axis is never confirmed, so a path through
// one leaves the bound infinite, named (the shipped 3-D set needs none: the
// alarm's turns are far from the axis).
//
// Per entry (cell, label) of the vertex table (eq. 4.4: inside the cell the
// field is a convex combination of the four vertex values, in the polar local
// coordinates lambda of Theorem 1), for any unit direction d with
// m = min_m d'u(v_m) > 0, d'x grows at least at m while the follower is in the
// cell, so it leaves within extent_d(cell) / m. The flight module confirms a
// crossing only once the estimate is the detection band b past the edge it
// crossed (formation_interface.cpp), still flying the old cell's field there,
// evaluated at the clamped local coordinates (PolarPartition::
// local_coordinates_clamped): a convex combination of the same vertex values.
// So the same m holds over the cell widened by the band past its exit edge,
// and extent_d of that widened region over m bounds the time to a confirmed
// crossing. The best of a grid of directions is taken (any one is a valid
// bound).
//
// Along the supervisor's paths (the decision table, from every initial state
// outside ring 1 until a ring-1 region): each commanded field costs its
// widened-box time; each detection into a region outside ring 1 adds tau_d
// (confirmation waits for tau_d too) and Delta t (Theorem 9's blend, during
// which progress is not assumed; its blocked facets hold, analysis/
// switch_blends.hpp). The alarm, admitted only on entering a region, costs
// nothing beyond that entry's; the DES admits it in every region, the flight
// module raises it only in the leader's sector outside the leader's ring (the
// leader is a fixed point of the partition frame), and only that is followed:
// without it ring 2 would be a loop of turns. A loop of region states outside ring 1 the
// supervisor can run round, a commanded entry with no bound, or a region state
// outside ring 1 that commands nothing leaves the bound infinite, named.
//
// Two computations, as everywhere a verdict is printed:
//  A the direction argument above;
//  B each bounded entry's flown field integrated (RK4, from a grid of starts
//    in the cell, interpolate_flown: the clamped interpolation the flight
//    module evaluates, not A's hull) until it leaves the widened box: a start
//    that stays longer than A's bound refuses.
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "synthesis/des/decision_table.hpp"
#include "synthesis/des/formation_supervisors.hpp"
#include "synthesis/formation/cell_controllers.hpp"
#include "synthesis/formation/vertex_optimiser.hpp"

namespace hfc::formation {

struct EntryExitTime {
  double in_cell_s = std::numeric_limits<double>::infinity();    ///< leaves the cell within (A)
  double confirmed_s = std::numeric_limits<double>::infinity();  ///< leaves the band-widened box within (A)
};
/// A's bounds for one feasible entry; infinite where no direction of the grid
/// shows progress (e.g. C0, or values pointing apart). Throws
/// std::invalid_argument if band_m is negative or not finite, or directions < 4.
EntryExitTime entry_exit_time(const PolarPartition& p, const CellLabelEntry& e, double band_m, int directions = 720);
/// 3-D (Theorems 6-7): the same over a spherical cell, directions spread on
/// the sphere (at least 8). The band cannot be reached past a theta facet of a
/// cell touching the polar axis (the detector's wedge distance r sin(phi)
/// sin(excess) vanishes there) nor past a cone within the band of the axis:
/// confirmed_s is then infinite.
EntryExitTime entry_exit_time(const SphericalPartition& p, const CellLabelEntry3& e, double band_m, int directions = 2000);

struct ReachTimeBound {
  double bound_s = std::numeric_limits<double>::infinity();  ///< over every start outside ring 1
  std::string worst_start;   ///< the initial region of the longest path
  std::string worst_path;    ///< its regions and labels, "R(5,3) C > R(5,3) Ctheta+ > R(5,4) Cr- > ..." (C: the alarm on entry)
  std::string unbounded;     ///< why the bound is infinite ("" when finite)
  std::map<std::string, double> by_start;  ///< the bound from each initial region outside ring 1 ("R(i,j)")
  int starts = 0;            ///< initial states outside ring 1
  int entries = 0;           ///< entries commanded outside ring 1 on the paths judged (each bounded, or the bound is infinite)
  double longest_entry_s = 0;  ///< the largest widened-box time among them
  // B
  int simulated = 0;               ///< integrated starts
  double simulated_longest_s = 0;  ///< the longest time a start took to leave its widened box
  double tightest_ratio = 0;       ///< max over entries of B's longest / A's bound (<= 1)
  int simulated_over = 0;          ///< starts that stayed longer than A's bound
  std::string first_over;
  bool certified() const { return unbounded.empty() && simulated > 0 && simulated_over == 0 && std::isfinite(bound_s); }
};

/// The closed-loop supervisor's decision table (region states named
/// "R(i,j)|..."), its cell graph, the vertex table it commands, tau_d,
/// Delta t (s), the detection band b (m) and the leader's position in the
/// partition frame (m; minus the desired offset: the alarm C is raised only
/// where the leader is in the way, flight/formation_interface.cpp). Throws std::invalid_argument
/// naming the argument if tau_d or Delta t is negative or not finite, b is
/// negative, or the graph and the partition disagree.
ReachTimeBound reach_time_bound(const des::DecisionTable& supervisor, const des::CellGraph& cells, const VertexTable& table, double tau_d_s,
                                double smoothing_s, double band_m, const Eigen::Vector2d& leader_m, int directions = 720);
/// 3-D: regions "R(i,j,k)", the leader in the partition's NED frame (the
/// alarm in its sector and cone, outside its ring); B integrates eight
/// starts per entry.
ReachTimeBound reach_time_bound(const des::DecisionTable& supervisor, const des::CellGraph& cells, const VertexTable3& table, double tau_d_s,
                                double smoothing_s, double band_m, const Eigen::Vector3d& leader_m, int directions = 2000);

}  // namespace hfc::formation
