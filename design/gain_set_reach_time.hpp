#pragma once
// The time-to-ring-1 bound (analysis/reach_time.hpp) recomputed from a loaded
// gain set's formation, i.e. from what the vehicle flies (its supervisor
// table, vertex values and partition as the loader read them), not from the
// design's objects: a second computation of the export's figure (tests), and
// the bound of each start region a campaign sets its flights against.
#include <Eigen/Dense>

#include "analysis/reach_time.hpp"
#include "flight/gain_set.hpp"

namespace hfc {

/// The bound for a follower flying `f` with the leader where `offset_m` (the
/// desired position relative to the leader: north, east, up) puts it in the
/// partition frame. Throws DesignError naming the set's field if the
/// formation cannot be read back (a label or region the partition lacks).
formation::ReachTimeBound reach_time_bound_of(const flight::FormationGains& f, const Eigen::Vector3d& offset_m);

}  // namespace hfc
