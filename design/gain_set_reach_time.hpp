#pragma once
// The time-to-ring-1 bound (analysis/reach_time.hpp) recomputed from a loaded
// gain set's formation, i.e. from what the vehicle flies (its supervisor
// table, vertex values and partition as the loader read them), not from the
// design's objects: a second computation of the export's figure (tests), and
// the bound of each start region a campaign sets its flights against.
#include <Eigen/Dense>
#include <limits>
#include <string>

#include "analysis/reach_time.hpp"
#include "flight/gain_set.hpp"

namespace hfc {

/// The bound for a follower flying `f` with the leader where `offset_m` (the
/// desired position relative to the leader: north, east, up) puts it in the
/// partition frame. Throws DesignError naming the set's field if the
/// formation cannot be read back (a label or region the partition lacks).
formation::ReachTimeBound reach_time_bound_of(const flight::FormationGains& f, const Eigen::Vector3d& offset_m);

/// The export's check "formation: time to ring 1 bounded (abstraction)"
/// re-derived from the set (every follower at its own offset) and set against
/// the sealed one (hfc-design gains verify): a sealed pass must be a
/// certified bound here with the same bound and worst start, to the figure's
/// four digits.
struct ReachTimeRecheck {
  bool judged = false;     ///< the set has a follower formation
  bool certified = false;  ///< re-derived: finite, and B agrees
  double bound_s = std::numeric_limits<double>::infinity();
  std::string worst_start, why_not;  ///< why_not: the re-derivation's unbounded or first_over
  bool sealed = false;     ///< the set's validation has the check (sets before it do not)
  bool agrees = true;      ///< false: the sealed check passed and the re-derivation does not give its figure
  std::string sealed_figure;
};
ReachTimeRecheck recheck_reach_time(const flight::GainSet& g);

}  // namespace hfc
